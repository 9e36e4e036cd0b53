// Calling something that must refuse a FIFO without opening it, in a test that must never hang:
// the call runs on its own thread; should it block on the FIFO for 20 s, a writer comes to free
// it, and the test fails instead of waiting for ever.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <exception>
#include <future>
#include <string>

namespace eodm::test {

// The message of what `call` threw (it must throw an std::exception), or "returned".
template <class Call>
std::string refusalOf(const std::string& fifo, Call call) {
  auto calling = std::async(std::launch::async, [&call] {
    try {
      call();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("returned");
  });
  if (calling.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << "blocked on the FIFO " << fifo;
    ::close(::open(fifo.c_str(), O_WRONLY | O_NONBLOCK));
  }
  return calling.get();
}

}  // namespace eodm::test
