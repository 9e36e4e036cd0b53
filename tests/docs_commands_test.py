#!/usr/bin/env python3
"""The docs run: every command a page shows is run, and its output compared with the page.

A page's example sessions are ``` blocks whose lines starting with "$ " are commands (a trailing
backslash continues one on the next line); the lines up to the next command or the block's end
are what the command prints, stdout and stderr together, and a non-zero exit shows as
"[exit status N]". The commands run in order, from a scratch copy of the repository's layout
(build/compiler/eodmc, maps/, ../shared/ when present), so that what they write stays out of the
source tree.

What legitimately varies is masked on both sides, and only that (docs/cli.md says so): the
"time (s)" line of `eodmc build`, and the nanosecond figures of a query's summary line. A block
that uses ../shared is skipped with a message when ../shared is absent, and one that uses
`--robot` when eodmc was built without the robot library.

The README's examples (indented lines starting with ./build/compiler/eodmc) must succeed, and
its C++ snippet must compile against the runtime and run. When the Python module is built
(EODM_DOCS_PYTHONPATH names its folder), docs/python.md's ```python examples and the example
scripts of examples/python/ must run too, with their default arguments.

Every page's examples run on a fresh clone: they read the bundled maps (maps/, maps/samples/),
and what uses the larger shared maps (../shared/maps, beside the repository, not part of it)
falls back to a bundled sample and says so. EODM_SHARED_DIR names another shared folder (one
that does not exist: the run of a fresh clone).

  docs_commands_test.py SOURCE_DIR EODMC RUNTIME_LIBRARY [PAGE ...]
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

MASKS = [
    (re.compile(r"^(\s*time \(s\)).*$"), r"\1 <timings>"),
    (re.compile(r"\b\d+ ns total, [\d.]+ ns/(query|sphere)\b"), r"<N> ns total, <N> ns/\1"),
]


def masked(text):
    lines = []
    for line in text.split("\n"):
        for pattern, replacement in MASKS:
            line = pattern.sub(replacement, line)
        lines.append(line.rstrip())
    return "\n".join(lines).strip("\n")


def sessions(page):
    """The page's blocks of commands: lists of (line number, command, expected output)."""
    lines = open(page, encoding="utf-8").read().split("\n")
    blocks, block, inside, i = [], None, False, 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            inside = not inside
            if inside:
                block = []
            elif block:
                blocks.append(block)
            i += 1
            continue
        if inside and line.startswith("$ "):
            number, command = i + 1, line[2:]
            while command.endswith("\\"):
                i += 1
                command = command[:-1] + " " + lines[i].strip()
            i += 1
            output = []
            while i < len(lines) and not lines[i].startswith("$ ") and not lines[i].startswith("```"):
                output.append(lines[i])
                i += 1
            block.append((number, command, "\n".join(output)))
            continue
        i += 1
    return blocks


def run(command, cwd):
    r = subprocess.run(["bash", "-c", command], cwd=cwd, capture_output=True, text=True, timeout=600)
    text = (r.stdout + r.stderr).rstrip("\n")
    if r.returncode != 0:
        text += ("\n" if text else "") + "[exit status %d]" % r.returncode
    return r.returncode, text


def scratch_layout(source, eodmc):
    """A directory that looks like the repository to the docs' commands: repo/build/compiler/eodmc,
    repo/build/python (the module, when built), repo/maps, repo/examples, and ../shared beside
    repo when the shared maps exist."""
    top = tempfile.mkdtemp(prefix="eodm-docs-")
    repo = os.path.join(top, "repo")
    os.makedirs(os.path.join(repo, "build", "compiler"))
    os.symlink(os.path.abspath(eodmc), os.path.join(repo, "build", "compiler", "eodmc"))
    python = os.environ.get("EODM_DOCS_PYTHONPATH", "")
    if python:
        os.symlink(os.path.abspath(python), os.path.join(repo, "build", "python"))
    for folder in ("maps", "examples"):
        os.symlink(os.path.join(source, folder), os.path.join(repo, folder))
    shared = os.path.normpath(os.environ.get("EODM_SHARED_DIR") or os.path.join(source, "..", "shared"))
    if os.path.isdir(shared):
        os.symlink(shared, os.path.join(top, "shared"))
    return top, repo, os.path.isdir(shared)


def robot_built():
    """ctest says whether eodmc was built with the robot library (EODMC_WITH_ROBOT=1)."""
    return os.environ.get("EODMC_WITH_ROBOT", "1") == "1"


def check_page(page, repo, have_shared, have_robot):
    failures = 0
    for block in sessions(page):
        commands = " ".join(c for _, c, _ in block)
        if "../shared" in commands and not have_shared:
            print("%s:%d: skipped: ../shared is absent" % (page, block[0][0]))
            continue
        if "--robot" in commands and not have_robot:
            print("%s:%d: skipped: eodmc was built without the robot library" % (page, block[0][0]))
            continue
        for number, command, expected in block:
            _, got = run(command, repo)
            if masked(got) != masked(expected):
                failures += 1
                print("%s:%d: `%s` printed something else than the page shows" % (page, number, command))
                print("--- the page\n%s\n--- the binary\n%s\n---" % (masked(expected), masked(got)))
    return failures


def check_python(page, repo):
    """docs/python.md's ```python blocks, each run as a script from the repository's root, and
    every example script of examples/python/ with its default arguments: each must succeed."""
    failures = 0
    interpreter = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    env = dict(os.environ, PYTHONPATH=os.path.join(repo, "build", "python"))
    env.pop("EODM_SHARED_DIR", None)  # the scripts look beside the scratch repository, as in a clone
    text = open(page, encoding="utf-8").read()
    scripts = [("%s, example %d" % (page, k + 1), ["-c", code])
               for k, code in enumerate(re.findall(r"```python\n(.*?)```", text, re.S))]
    examples = os.path.join(repo, "examples", "python")
    scripts += [(os.path.join("examples", "python", name), [os.path.join("examples", "python", name)])
                for name in sorted(os.listdir(examples)) if name.endswith(".py")]
    for name, args in scripts:
        r = subprocess.run([interpreter] + args, cwd=repo, env=env, capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            failures += 1
            print("%s failed (exit status %d):\n%s%s" % (name, r.returncode, r.stdout, r.stderr))
        else:
            print("%s ran:\n%s" % (name, r.stdout.rstrip("\n")))
    return failures


def check_readme(readme, repo, runtime_library, source):
    failures = 0
    text = open(readme, encoding="utf-8").read()
    for line in text.split("\n"):
        if line.startswith("    ./build/compiler/eodmc") or line.startswith("    printf") and "eodmc" in line:
            status, got = run(line.strip(), repo)
            if status != 0:
                failures += 1
                print("%s: `%s` failed:\n%s" % (readme, line.strip(), got))
    snippet = re.search(r"```cpp\n(.*?)```", text, re.S)
    if snippet:
        code = snippet.group(1).split("\n")
        includes = [l for l in code if l.startswith("#include")]
        body = [l for l in code if not l.startswith("#include")]
        program = "\n".join(includes + ["#include <cstdio>", "int main() {"] + body +
                           ["  std::printf(\"%g %d %g %d %g %g\\n\", d, hit, e, ball, s, m.t);", "}"])
        cpp = os.path.join(repo, "readme_snippet.cpp")
        open(cpp, "w").write(program)
        exe = os.path.join(repo, "readme_snippet")
        compiler = os.environ.get("CXX", "c++")
        flags = os.environ.get("EODM_DOCS_CXXFLAGS", "")
        status, got = run("%s -std=c++17 -Wall -Wextra -Werror -Wno-unused-variable %s -I%s -I%s %s %s -o %s" %
                          (compiler, flags, os.path.join(source, "runtime", "include"),
                           os.path.join(source, "format", "include"), cpp, runtime_library, exe), repo)
        if status != 0:
            failures += 1
            print("%s: the C++ snippet does not compile:\n%s" % (readme, got))
        else:
            run("./build/compiler/eodmc build maps/rooms-64.lin -o build/rooms-64.eodm", repo)
            status, got = run(exe, repo)
            if status != 0:
                failures += 1
                print("%s: the C++ snippet fails:\n%s" % (readme, got))
    return failures


def main():
    if len(sys.argv) < 4:
        print(__doc__)
        return 2
    source, eodmc, runtime_library = (os.path.abspath(a) for a in sys.argv[1:4])
    pages = sys.argv[4:] or [os.path.join(source, "docs", "cli.md"), os.path.join(source, "docs", "robot.md")]
    top, repo, have_shared = scratch_layout(source, eodmc)
    try:
        have_robot = robot_built()
        failures = sum(check_page(page, repo, have_shared, have_robot) for page in pages)
        failures += check_readme(os.path.join(source, "README.md"), repo, runtime_library, source)
        if os.environ.get("EODM_DOCS_PYTHONPATH"):
            failures += check_python(os.path.join(source, "docs", "python.md"), repo)
        else:
            print("docs/python.md and examples/python/: skipped: the Python module is not built")
    finally:
        shutil.rmtree(top, ignore_errors=True)
    print("%d command(s) disagree with the docs" % failures if failures else "every command prints what the docs show")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
