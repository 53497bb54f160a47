// A full disk and a read-only output folder (issue 26): exit 2 naming the output, no partial
// file, an existing output left intact. Each case mounts a small tmpfs of its own in a private
// mount namespace (`unshare -rm`: root, or a user namespace), which vanishes with the command;
// where neither is allowed the tests skip, saying so. (A file-size limit mid-write:
// Cli.AFileSizeLimitMidWriteLeavesNothingHalfWritten.)
#include <gtest/gtest.h>

#include <optional>

#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;

struct SmallDiskResult {
  int exitCode = -1;     // of twopass
  std::string err;       // its stderr
  std::string listing;   // the files left on the small filesystem, one a line
  std::string existing;  // what the file that was there before holds afterwards
};

// In `dir` (holding the scene), mounts a tmpfs of `kilobytes` at dir/disk, puts "previous
// output" in disk/EXISTING, fills all but `freeKilobytes` (0: leave it), makes it read-only
// when asked, then runs twopass with `arguments` (relative to `dir`). nullopt when the mount
// is not allowed here.
std::optional<SmallDiskResult> runOnSmallDisk(const fs::path& dir, int kilobytes, int freeKilobytes, bool readOnly,
                                              const std::string& existing, const std::string& arguments) {
  // Quoted by appending: `"'" + std::string` trips a GCC 12 -Wrestrict false positive.
  auto quoted = [](const fs::path& path) { return std::string(1, '\'').append(path.string()).append(1, '\''); };
  const std::string d = quoted(dir);
  std::string script = "cd " + d + " && mkdir -p disk && mount -t tmpfs -o size=" + std::to_string(kilobytes) +
                       "k tmpfs disk || exit 99\n";
  script += "printf 'previous output' > disk/" + existing + "\n";
  if (freeKilobytes > 0)  // tmpfs counts whole 4 KiB pages
    script += "head -c " + std::to_string((kilobytes - 4 - freeKilobytes) * 1024) + " /dev/zero > disk/filler\n";
  if (readOnly) script += "mount -o remount,ro disk || exit 98\n";
  script += quoted(twopassExecutable()) + " " + arguments + " > /dev/null 2> err.txt < /dev/null\n";
  script += "echo $? > code.txt\nls -A disk > listing.txt\ncat disk/" + existing + " > existing.txt\n";
  std::ofstream(dir / "script.sh") << script;
  const std::string command = "unshare -rm sh " + d + "/script.sh > " + d + "/unshare.txt 2>&1";
  const int status = std::system(command.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  SmallDiskResult r;
  r.exitCode = std::stoi(readText(dir / "code.txt"));
  r.err = readText(dir / "err.txt");
  r.listing = readText(dir / "listing.txt");
  r.existing = readText(dir / "existing.txt");
  return r;
}

#define SKIP_WITHOUT_SMALL_DISK(result, dir)                                                               \
  if (!(result))                                                                                          \
  GTEST_SKIP() << "cannot mount a small tmpfs here (needs root or unprivileged user namespaces): "       \
               << readText((dir) / "unshare.txt")

std::string withoutFiller(std::string listing) {
  const size_t at = listing.find("filler\n");
  if (at != std::string::npos) listing.erase(at, 7);
  return listing;
}

const std::string kRender = "render tiny.gltf --method path --spp 1 --resolution 256x256 --quiet -o disk/out.exr";

TEST(CliDisk, AFullDiskLeavesTheExistingImageAndNoTemporary) {
  const auto dir = freshTestDir("disk-full");
  writeTinyScene(dir);
  const auto r = runOnSmallDisk(dir, 64, 8, false, "out.exr", kRender);
  SKIP_WITHOUT_SMALL_DISK(r, dir);
  EXPECT_EQ(r->exitCode, 2) << r->err;
  EXPECT_NE(r->err.find("cannot write 'disk/out.exr': No space left on device"), std::string::npos) << r->err;
  EXPECT_EQ(withoutFiller(r->listing), "out.exr\n");
  EXPECT_EQ(r->existing, "previous output");
}

TEST(CliDisk, AReadOnlyFolderLeavesTheExistingImage) {
  const auto dir = freshTestDir("disk-read-only");
  writeTinyScene(dir);
  const auto r = runOnSmallDisk(dir, 1024, 0, true, "out.exr", kRender);
  SKIP_WITHOUT_SMALL_DISK(r, dir);
  EXPECT_EQ(r->exitCode, 2) << r->err;
  EXPECT_NE(r->err.find("cannot write 'disk/out.exr': directory 'disk' is not writable (Read-only file system)"),
            std::string::npos)
      << r->err;
  EXPECT_EQ(r->listing, "out.exr\n");
  EXPECT_EQ(r->existing, "previous output");
}

const std::string kPass1 = "pass1 tiny.gltf --particles 20000 -q -o disk/tiny.tp1";

TEST(CliDisk, AFullDiskLeavesTheExistingSolutionAndNoPartialFile) {
  const auto dir = freshTestDir("disk-full-pass1");
  writeTinyScene(dir);
  const auto r = runOnSmallDisk(dir, 64, 4, false, "tiny.tp1", kPass1);
  SKIP_WITHOUT_SMALL_DISK(r, dir);
  EXPECT_EQ(r->exitCode, 2) << r->err;
  EXPECT_NE(r->err.find("disk/tiny.tp1: writing the pass-1 solution failed (No space left on device)"),
            std::string::npos)
      << r->err;
  EXPECT_EQ(withoutFiller(r->listing), "tiny.tp1\n");
  EXPECT_EQ(r->existing, "previous output");
}

TEST(CliDisk, AReadOnlyFolderLeavesTheExistingSolution) {
  const auto dir = freshTestDir("disk-read-only-pass1");
  writeTinyScene(dir);
  const auto r = runOnSmallDisk(dir, 1024, 0, true, "tiny.tp1", kPass1);
  SKIP_WITHOUT_SMALL_DISK(r, dir);
  EXPECT_EQ(r->exitCode, 2) << r->err;
  EXPECT_NE(r->err.find("disk/tiny.tp1: cannot write the pass-1 solution"), std::string::npos) << r->err;
  EXPECT_NE(r->err.find("Read-only file system"), std::string::npos) << r->err;
  EXPECT_EQ(r->listing, "tiny.tp1\n");
  EXPECT_EQ(r->existing, "previous output");
}

}  // namespace
}  // namespace twopass::test
