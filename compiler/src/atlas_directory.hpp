// The files of an atlas directory and the one way each changes (docs/atlas.md, "Updates"):
//   DIR/tiles/<hash>.eodm             immutable, named by content: written once, never rewritten
//   DIR/generations/<g>.eodm-atlas    every generation's manifest, kept until gc removes it
//   DIR/manifest.eodm-atlas           the current generation: replaced by rename, last
//   DIR/writer.lock                   held (flock) by the one eodmc that writes DIR
// Every file is written to a temporary beside it, fsynced and renamed into place, and its
// directory fsynced before the next step, so that a reader, or a crash, sees a whole generation.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eodm/atlas_format.hpp"
#include "eodm/content_hash.hpp"

namespace eodmc {

std::string manifestPath(const std::string& dir);
std::string tilePath(const std::string& dir, const eodm::format::ContentHash& hash);
std::string generationPath(const std::string& dir, uint64_t generation);

// The hash a tile file's name gives ("<32 hex digits>.eodm"), else none.
std::optional<eodm::format::ContentHash> tileNameHash(const std::string& name);

// A directory's entries but . and .., sorted; none for a directory that does not exist.
std::vector<std::string> directoryEntries(const std::string& dir);

// Holds DIR/writer.lock for the object's life: an update, gc, pull or build of DIR runs alone.
// `create`: DIR is made first if missing. DIR/tiles and DIR/generations are made, under the
// lock, where missing. Throws std::runtime_error naming the directory when another writer
// holds it.
class AtlasWriterLock {
 public:
  AtlasWriterLock(const std::string& dir, bool create);
  ~AtlasWriterLock();
  AtlasWriterLock(const AtlasWriterLock&) = delete;
  AtlasWriterLock& operator=(const AtlasWriterLock&) = delete;

 private:
  int fd_ = -1;
};

// The generations DIR/generations/ holds, ascending.
std::vector<uint64_t> storedGenerations(const std::string& dir);

// What an interrupted writer left (under the lock nobody else writes): the temporaries of the
// manifest, generation and tile files, and generation files newer than `current`, the current
// manifest's generation, which no manifest published (0: none is known; those stay). Returns
// the paths removed.
std::vector<std::string> removeDebris(const std::string& dir, uint64_t current);

// The generation after every one DIR has seen: `current` and the generation files.
uint64_t nextGeneration(const std::string& dir, uint64_t current);

// The manifest's bytes for `header` (its checksums filled in here) and `records`.
std::vector<unsigned char> manifestBytes(eodm::format::AtlasHeader header, const std::vector<eodm::format::TileRecord>& records);

// fsync of a directory: the names renamed into it are durable.
void syncDirectory(const std::string& path);

// Called with the name of each step as it completes, for tests that stop a writer there.
using AtlasStep = std::function<void(const char* step)>;

// Publishes a generation whose tiles are already in DIR/tiles (and synced): its generation file,
// then the manifest, each written atomically and synced ("generation", then "manifest").
void publishManifest(const std::string& dir, const std::vector<unsigned char>& bytes, uint64_t generation,
                     const AtlasStep& step);

}  // namespace eodmc
