// Output safety (issue 7): a report, trajectory, deck or export is written completely or not at
// all. A failing write (missing or read-only directory, a directory in the way, the file-size
// limit hit half-way) leaves no partial file and no temporary file, and an existing file stays as
// it was; outputs named by --trajectory and --output are not replaced without --force.
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <utility>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "grainscale/error.hpp"
#include "grainscale/file_output.hpp"
#include "skip.hpp"
#include "temp_dir.hpp"

using Catch::Matchers::Contains;
using grainscale::ExistingFile;
using grainscale::write_file_atomically;
using grainscale::test::run_cli;
using grainscale::test::slurp;
using grainscale::test::TempDir;

namespace {

// The names in a directory (to show nothing was left behind, not even "<file>.tmp.XXXXXX").
std::vector<std::string> listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Runs `call` in a child process whose file-size limit is `limit_bytes` (SIGXFSZ ignored, so
// write() fails with EFBIG half-way). Returns the child's exit code: 0 if `call` threw
// grainscale::Error, 1 if it returned, 2 for anything else.
template <class Call>
int with_file_size_limit(rlim_t limit_bytes, Call call) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{limit_bytes, limit_bytes};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      call();
      ::_exit(1);
    } catch (const grainscale::Error&) {
      ::_exit(0);
    } catch (...) {
      ::_exit(2);
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kCollide =
    "collide --youngs 20.6e10 --poisson 0.29 --density 7700 --damping 2e-5 --radius 0.1 --speed 1 --criterion force";

}  // namespace

TEST_CASE("write_file_atomically writes, replaces, and refuses to replace when asked") {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  write_file_atomically(path, "first\n");
  CHECK(slurp(path) == "first\n");
  // Permissions as a plain create would give them (0666 minus the umask), not mkstemp's 0600.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  CHECK((std::filesystem::status(path).permissions() & std::filesystem::perms::all) ==
        static_cast<std::filesystem::perms>(0666 & ~mask));
  write_file_atomically(path, "second\n");
  CHECK(slurp(path) == "second\n");
  CHECK_THROWS_AS(write_file_atomically(path, "third\n", ExistingFile::refuse), grainscale::InputError);
  CHECK_THROWS_WITH(write_file_atomically(path, "third\n", ExistingFile::refuse), Contains("already exists"));
  CHECK(slurp(path) == "second\n");
  write_file_atomically(dir.file("new.txt"), "", ExistingFile::refuse);  // empty content, new file
  CHECK(listing(dir.path()) == std::vector<std::string>{"new.txt", "out.txt"});
}

TEST_CASE("a failing write leaves no partial or temporary file and an existing file unchanged") {
  TempDir dir;
  SECTION("missing directory") {
    const std::string path = dir.file("no/such/dir/out.txt");
    CHECK_THROWS_AS(write_file_atomically(path, "x"), grainscale::Error);
    CHECK_THROWS_WITH(write_file_atomically(path, "x"), Contains(path) && Contains("No such file or directory"));
    CHECK(listing(dir.path()).empty());
  }
  SECTION("a directory is in the way") {
    std::filesystem::create_directory(dir.file("out.txt"));
    CHECK_THROWS_WITH(write_file_atomically(dir.file("out.txt"), "x"), Contains("rename failed"));
    CHECK(listing(dir.path()) == std::vector<std::string>{"out.txt"});
    CHECK(std::filesystem::is_directory(dir.file("out.txt")));
  }
  SECTION("the file-size limit is hit half-way through the write") {
    const std::string path = dir.file("out.txt");
    write_file_atomically(path, "old content\n");
    const std::string big(1 << 20, 'x');  // 1 MiB against a 64 KiB limit
    CHECK(with_file_size_limit(64 * 1024, [&] { write_file_atomically(path, big); }) == 0);
    CHECK(slurp(path) == "old content\n");
    CHECK(listing(dir.path()) == std::vector<std::string>{"out.txt"});
  }
}

// Its own test case (not a section of the one above), so that running as root skips only this check.
TEST_CASE("a write into a read-only directory fails and leaves nothing") {
  if (::geteuid() == 0) {
    GRAINSCALE_SKIP("running as root: directory permissions are not enforced; the CLI test below uses setpriv");
  }
  TempDir dir;
  std::filesystem::create_directory(dir.file("ro"));
  std::filesystem::permissions(dir.file("ro"), std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  CHECK_THROWS_WITH(write_file_atomically(dir.file("ro/out.txt"), "x"), Contains("Permission denied"));
  std::filesystem::permissions(dir.file("ro"), std::filesystem::perms::owner_all);
  CHECK(listing(dir.file("ro")).empty());
}

TEST_CASE("collide --trajectory refuses an existing file unless --force, and a failed write leaves nothing") {
  TempDir dir;
  const std::string path = dir.file("trajectory.csv");
  dir.write("trajectory.csv", "keep me\n");
  const auto refused = run_cli(kCollide + " --trajectory " + path);
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Contains("--trajectory " + path) && Contains("already exists") && Contains("--force"));
  CHECK(slurp(path) == "keep me\n");

  const auto forced = run_cli(kCollide + " --trajectory " + path + " --force");
  CHECK(forced.exit_code == 0);
  const std::string csv = slurp(path);
  CHECK(csv.rfind("criterion,time_s,", 0) == 0);
  CHECK(csv.size() > 4096);

  // --force over the good file with a 2 KiB file-size limit: the write fails half-way; the old
  // trajectory stays whole, no temporary file is left.
  const auto limited = run_cli(kCollide + " --trajectory " + path + " --force", "trap '' XFSZ; ulimit -f 2;");
  CHECK(limited.exit_code == 1);
  CHECK_THAT(limited.err, Contains("cannot write " + path) && Contains("File too large"));
  CHECK(slurp(path) == csv);
  CHECK(listing(dir.path()) == std::vector<std::string>{"trajectory.csv"});

  const auto missing = run_cli(kCollide + " --trajectory " + dir.file("no/dir/t.csv"));
  CHECK(missing.exit_code == 1);
  CHECK_THAT(missing.err, Contains(dir.file("no/dir/t.csv")));
  CHECK(listing(dir.path()) == std::vector<std::string>{"trajectory.csv"});
}

TEST_CASE("collide --trajectory into a read-only directory fails with exit 1 and leaves nothing") {
  TempDir dir;
  const std::filesystem::path ro = dir.path() / "ro";
  std::filesystem::create_directory(ro);
  namespace fs = std::filesystem;
  // Readable and searchable by everyone (also by 'nobody' below), writable by no one.
  fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                          fs::perms::others_read | fs::perms::others_exec);
  // root ignores permissions: run the CLI as 'nobody'.
  const std::string prefix = ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups" : "";
  const auto r = run_cli(kCollide + " --trajectory " + (ro / "t.csv").string(), prefix);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Contains("cannot write " + (ro / "t.csv").string()) && Contains("Permission denied"));
  CHECK(listing(ro).empty());
}

TEST_CASE("materials export --output refuses an existing file unless --force") {
  TempDir dir;
  const std::string path = dir.write("export.csv", "keep me\n");
  const std::string env = "env -u GRAINSCALE_DB XDG_DATA_HOME=" + dir.file("xdg");
  const auto refused = run_cli("materials export --output " + path, env);
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Contains("--output " + path) && Contains("--force"));
  CHECK(slurp(path) == "keep me\n");
  const auto forced = run_cli("materials export --output " + path + " --force", env);
  CHECK(forced.exit_code == 0);
  CHECK(slurp(path).rfind("name,aliases,category,", 0) == 0);
}

namespace {

// Runs the CLI with its standard output redirected to `stdout_target` (e.g. /dev/full), stderr to
// a file, in a child whose file-size limit is `limit_bytes` (0: none) and whose SIGXFSZ has the
// default disposition, as a batch job's would (the test runner may ignore it; the child must not
// inherit that). Returns the exit code (or -signal) and stderr.
std::pair<int, std::string> run_cli_raw(const std::vector<std::string>& args, const std::string& stdout_target,
                                        const TempDir& dir, rlim_t limit_bytes = 0) {
  const std::string err = dir.file("stderr.txt");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_DFL);
    if (limit_bytes > 0) {
      rlimit lim{limit_bytes, limit_bytes};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    ::setenv("XDG_DATA_HOME", dir.file("xdg").c_str(), 1);
    ::unsetenv("GRAINSCALE_DB");
    const int out = ::open(stdout_target.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int errfd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || errfd < 0) ::_exit(127);
    ::dup2(out, 1);
    ::dup2(errfd, 2);
    std::vector<char*> argv{const_cast<char*>(GRAINSCALE_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(GRAINSCALE_CLI, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return {code, slurp(err)};
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

const std::string kExamples = GRAINSCALE_EXAMPLES_DIR;

}  // namespace

TEST_CASE("every verb that prints exits 1 naming standard output when it cannot be written (/dev/full)") {
  TempDir dir;
  const std::vector<std::string> commands = {
      kCollide,
      kCollide + " --json",
      "scale " + kExamples + "/steel_spheres.json",
      "scale " + kExamples + "/steel_spheres.json --json",
      "plan " + kExamples + "/steel_spheres.json",
      "match " + kExamples + "/steel_spheres.json",
      "materials list",
      "materials show steel",
      "materials search --elastic-constant 2.92e6",
      "materials export",
      "materials export --format json",
      "accuracy --beta 0.1 --rel-tols 1e-4 --verlet-steps 20 --timing-budget 0",
      "fit-damping --data " + kExamples + "/calibration/steel_drops.csv --material steel --radius 0.01",
      "simulate " + std::string(GRAINSCALE_TEST_DATA_DIR) + "/inclined_plane_small.json --export " + dir.file("decks") +
          " --json",
      "--help",
      "--version",
  };
  for (const std::string& command : commands) {
    INFO(command);
    const auto [code, err] = run_cli_raw(words(command), "/dev/full", dir);
    CHECK(code == 1);
    CHECK_THAT(err, Contains("cannot write standard output: No space left on device"));
  }
}

TEST_CASE("under a file-size limit with SIGXFSZ at its default, writes fail with EFBIG: exit 1, no temporary file") {
  TempDir dir;
  std::filesystem::create_directory(dir.file("out"));
  // A file written by the verb: the export is about 30 kB against a 4 KiB limit.
  const std::string path = dir.file("out/export.csv");
  auto [code, err] = run_cli_raw({"materials", "export", "--output", path}, dir.file("stdout.txt"), dir, 4096);
  CHECK(code == 1);
  CHECK_THAT(err, Contains("cannot write " + path) && Contains("File too large"));
  CHECK(listing(dir.file("out")).empty());
  // Standard output redirected into a file under the same limit.
  std::tie(code, err) = run_cli_raw({"materials", "export"}, dir.file("out/stdout.csv"), dir, 4096);
  CHECK(code == 1);
  CHECK_THAT(err, Contains("cannot write standard output: File too large"));
  // The trajectory writer, and simulate's decks.
  std::tie(code, err) =
      run_cli_raw(words(kCollide + " --trajectory " + dir.file("out/t.csv")), dir.file("stdout.txt"), dir, 2048);
  CHECK(code == 1);
  CHECK_THAT(err, Contains("File too large"));
  std::tie(code, err) = run_cli_raw(words("simulate " + std::string(GRAINSCALE_TEST_DATA_DIR) +
                                          "/inclined_plane_small.json --export " + dir.file("out/decks")),
                                    dir.file("stdout.txt"), dir, 2048);
  CHECK(code == 1);
  CHECK_THAT(err, Contains("File too large"));
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.file("out"))) {
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  }
}

TEST_CASE("SIGTERM or SIGINT during an atomic write removes the temporary file") {
  for (const int signal : {SIGTERM, SIGINT}) {
    TempDir dir;
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::signal(signal, SIG_DFL);
      const std::string big(std::size_t{256} << 20, 'x');  // 256 MiB: long enough to be caught mid-write
      write_file_atomically(dir.file("out.bin"), big);
      ::_exit(0);
    }
    // Wait for the temporary file, then interrupt.
    bool seen = false;
    for (int i = 0; i < 200000 && !seen; ++i) {
      for (const std::string& name : listing(dir.path())) seen = seen || name.find("out.bin.tmp.") == 0;
      if (!seen) ::usleep(100);
    }
    ::kill(pid, signal);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(seen);
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == signal);
    CHECK(listing(dir.path()).empty());
  }
}
