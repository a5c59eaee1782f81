// OutputSet and TempFile: outputs that are inputs (by identity, whatever the spelling), missing or
// unwritable folders, non-regular inputs, staged writes committed all together, temp files
// removed on failure and on SIGTERM, pre-existing files left alone.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "io/output_guard.hpp"
#include "io/temp_file.hpp"
#include "io_support.hpp"
#include "support.hpp"

using namespace lucent;
namespace fs = std::filesystem;

namespace {
void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
}  // namespace

TEST_CASE("io: OutputSet refuses an output that is an input, by file identity", "[io][guard]") {
  test::TempDir dir;
  const std::string in = dir.file("s.exr");
  write_text(in, "input");
  fs::create_directory(dir.file("sub"));
  fs::create_hard_link(in, dir.file("hard.exr"));
  fs::create_symlink(in, dir.file("link.exr"));
  for (const std::string& out :
       {in, dir.file("./s.exr"), dir.file("sub/../s.exr"), dir.file("hard.exr"), dir.file("link.exr")}) {
    OutputSet set;
    set.input(in, "sample");
    set.output(out, "-o");
    const std::string msg = test::input_error([&] { set.check(); });
    INFO(out);
    CHECK(msg.find("same file as the input given as sample") != std::string::npos);
    CHECK(msg.find(out) == 0);
  }
  CHECK(test::read_text(in) == "input");
}

TEST_CASE("io: OutputSet refuses two outputs naming one file", "[io][guard]") {
  test::TempDir dir;
  OutputSet set;
  set.output(dir.file("m.exr"), "-o");
  set.output(dir.file("./m.exr"), "--subedit");
  CHECK(test::input_error([&] { set.check(); }).find("is also the output of -o") != std::string::npos);
}

TEST_CASE("io: OutputSet checks output folders and names before work", "[io][guard]") {
  test::TempDir dir;
  CHECK(test::input_error([&] { OutputSet().output("", "-o"); }).find("-o: the output file name is empty") !=
        std::string::npos);
  {
    OutputSet set;
    set.output(dir.file("missing/m.exr"), "-o");
    CHECK(test::input_error([&] { set.check(); }).find("does not exist") != std::string::npos);
  }
  {
    OutputSet set;
    set.output(dir.path().string(), "-o");
    CHECK(test::input_error([&] { set.check(); }).find("is a folder") != std::string::npos);
  }
  if (::geteuid() != 0) {  // root writes into read-only folders anyway
    fs::create_directory(dir.file("ro"));
    fs::permissions(dir.file("ro"), fs::perms::owner_read | fs::perms::owner_exec);
    OutputSet set;
    set.output(dir.file("ro/m.exr"), "-o");
    CHECK(test::input_error([&] { set.check(); }).find("cannot write into the folder") != std::string::npos);
    fs::permissions(dir.file("ro"), fs::perms::owner_all);
  }
  CHECK(test::list_dir(dir.path()).size() <= 1);  // the probe leaves nothing
}

TEST_CASE("io: OutputSet inputs must be regular files", "[io][guard]") {
  test::TempDir dir;
  const std::string fifo = dir.file("pipe");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(test::input_error([&] { OutputSet().input(fifo, "sample"); }).find("not a regular file") != std::string::npos);
  CHECK(test::input_error([&] { OutputSet().input(dir.path().string(), "sample"); }).find("is a folder") !=
        std::string::npos);
  CHECK(test::input_error([&] { OutputSet().input(dir.file("nope"), "sample"); }).find("no such file") !=
        std::string::npos);
}

TEST_CASE("io: OutputSet commits all outputs or none, never removing a pre-existing file", "[io][guard]") {
  test::TempDir dir;
  const std::string a = dir.file("a.txt"), b = dir.file("b.txt");
  write_text(a, "old a");
  {
    OutputSet set;
    set.output(a, "-o");
    set.output(b, "--other");
    set.check();
    write_text(set.stage(a), "new a");
    // b fails before it is written: the set goes out of scope uncommitted.
  }
  CHECK(test::read_text(a) == "old a");
  CHECK(test::list_dir(dir.path()) == std::vector<std::string>{"a.txt"});
  {
    OutputSet set;
    set.output(a, "-o");
    set.output(b, "--other");
    set.check();
    write_text(set.stage(a), "new a");
    write_text(set.stage(b), "new b");
    CHECK(test::read_text(a) == "old a");  // nothing visible before commit
    set.commit();
  }
  CHECK(test::read_text(a) == "new a");
  CHECK(test::read_text(b) == "new b");
  CHECK(test::list_dir(dir.path()) == std::vector<std::string>{"a.txt", "b.txt"});
}

TEST_CASE("io: OutputSet output folders appear only at commit", "[io][guard]") {
  test::TempDir dir;
  const std::string out = dir.file("textures");
  {
    OutputSet set;
    set.output_dir(out, "DIR");
    set.output(out + "/F.0.exr", "DIR");
    set.check();
    write_text(set.stage(out + "/F.0.exr"), "f");
    CHECK_FALSE(fs::exists(out));
  }
  CHECK(test::list_dir(dir.path()).empty());
  {
    OutputSet set;
    set.output_dir(out, "DIR");
    set.output(out + "/F.0.exr", "DIR");
    set.check();
    write_text(set.stage(out + "/F.0.exr"), "f");
    set.commit();
  }
  CHECK(test::read_text(out + "/F.0.exr") == "f");
  CHECK(test::list_dir(dir.path()) == std::vector<std::string>{"textures"});
}

TEST_CASE("io: temp files are removed when SIGTERM kills the process", "[io][guard]") {
  test::TempDir dir;
  const std::string target = dir.file("out.exr");
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::signal(SIGTERM, SIG_DFL);  // Catch2's handler is not the program's
    io::install_signal_cleanup();
    io::TempFile t(target);
    const char c = 'x';
    (void)::write(fds[1], &c, 1);  // the temp file exists now
    for (;;) ::pause();
  }
  char c = 0;
  REQUIRE(::read(fds[0], &c, 1) == 1);
  CHECK(test::list_dir(dir.path()).size() == 1);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(fds[0]);
  ::close(fds[1]);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);
  CHECK(test::list_dir(dir.path()).empty());
}
