// `twopass farm slurm` without a cluster: the scripts it writes (--dry-run), the sbatch calls
// it makes (a stand-in sbatch on PATH that records them), and every mistake refused with
// exit 1 before anything is written or submitted. The real cluster: tests/farm/.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <thread>

#include "cli/farm_slurm.h"
#include "cli/render_frames.h"
#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;

const std::string kFarm =
    "farm slurm tiny.gltf --frames 1-5 --chunk 2 -o 'out/t.####.exr' --shared shared --method final --spp 2 "
    "--resolution 8x8 --particles 20000 --seed 7";

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

// A folder with the tiny scene and out/, and a bin/ whose sbatch and scancel stand in for
// Slurm's: each call's arguments go to calls.txt, sbatch prints the next job id (42, 43...)
// or, from call `failFrom` on, fails as sbatch does.
fs::path farmFolder(const std::string& name, int failFrom = 0) {
  const fs::path dir = freshTestDir(name);
  writeTinyScene(dir);
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "bin");
  std::ofstream(dir / "bin" / "sbatch") << "#!/bin/sh\necho \"sbatch $*\" >> '" << (dir / "calls.txt").string()
                                        << "'\nn=$(grep -c ^sbatch '" << (dir / "calls.txt").string() << "')\n"
                                        << "if [ " << failFrom << " -gt 0 ] && [ $n -ge " << failFrom
                                        << " ]; then echo 'sbatch: error: Batch job submission failed' >&2; exit 1; "
                                           "fi\necho \"$((n + 41));cluster\"\n";
  std::ofstream(dir / "bin" / "scancel") << "#!/bin/sh\necho \"scancel $*\" >> '" << (dir / "calls.txt").string()
                                         << "'\n";
  fs::permissions(dir / "bin" / "sbatch", fs::perms::owner_all);
  fs::permissions(dir / "bin" / "scancel", fs::perms::owner_all);
  return dir;
}

CommandResult farmWithFakeSlurm(const fs::path& dir, const std::string& arguments) {
  return runTwopass(arguments, dir, "PATH='" + (dir / "bin").string() + ":/usr/bin:/bin'");
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

TEST(CliFarm, ChunksAndFrameListsAreWhatEachTaskRenders) {
  using Frames = std::vector<int64_t>;
  EXPECT_EQ(cli::frameChunks({1, 2, 3, 4, 5}, 2), (std::vector<Frames>{{1, 2}, {3, 4}, {5}}));
  EXPECT_EQ(cli::frameChunks({9, 2, 5}, 5), (std::vector<Frames>{{9, 2, 5}}));
  EXPECT_EQ(cli::frameListText({1, 2, 3, 4}), "1-4");
  EXPECT_EQ(cli::frameListText({1, 3, 5, 7, 8}), "1-7x2,8");
  EXPECT_EQ(cli::frameListText({5, 6}), "5-6");
  EXPECT_EQ(cli::frameListText({5, 7}), "5,7");
  EXPECT_EQ(cli::frameListText({9, 2, 5, 6, 0}), "9,2,5-6,0");
  for (const std::string list : {"1-240x2", "1,5,9", "7", "0-10,20-40x5,3", "100-1,"})
    try {
      const Frames frames = cli::parseFrameList(list);
      EXPECT_EQ(cli::parseFrameList(cli::frameListText(frames)), frames) << list;
    } catch (const std::exception&) {
      EXPECT_EQ(list, "100-1,");  // the one list here that is refused
    }
  EXPECT_EQ(cli::shellQuoted("it's a/b"), "'it'\\''s a/b'");
  EXPECT_EQ(cli::shellWord("/a/b-c_d.exr"), "/a/b-c_d.exr");
  EXPECT_EQ(cli::shellWord("f.####.exr"), "'f.####.exr'");
  EXPECT_EQ(cli::shellWord(""), "''");
}

TEST(CliFarm, DryRunWritesTheScriptsAndSubmitsNothing) {
  const fs::path dir = farmFolder("farm-dry");
  const CommandResult r = farmWithFakeSlurm(
      dir, kFarm + " --partition short --time-limit 0-01:30:00 --cpus-per-task 2 --max-running 3 "
                   "--sbatch-arg=--mem=1G --dry-run");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "calls.txt"));
  EXPECT_EQ(filesIn(dir / "shared"), (std::set<std::string>{"logs", "tiny.frames.sbatch", "tiny.pass1.sbatch"}));
  const std::string passOne = readText(dir / "shared" / "tiny.pass1.sbatch");
  const std::string frames = readText(dir / "shared" / "tiny.frames.sbatch");
  const std::string shared = (dir / "shared").string(), scene = (dir / "tiny.gltf").string();
  for (const std::string& script : {passOne, frames}) {
    EXPECT_NE(script.find("#SBATCH --partition=short\n"), std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --time=0-01:30:00\n"), std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << script;
    EXPECT_NE(script.find("# Written by: twopass farm slurm tiny.gltf --frames 1-5"), std::string::npos) << script;
  }
  EXPECT_NE(passOne.find("#SBATCH --output=" + shared + "/logs/tiny.pass1-%j.log\n"), std::string::npos) << passOne;
  // Pass 1 gets the pass-1 options, with the threads Slurm gave the job, into its own file.
  EXPECT_NE(passOne.find(" pass1 " + scene + " --particles 20000 --seed 7 --threads "
                         "\"${SLURM_CPUS_ON_NODE:-1}\" -o \"$partial\"\n"),
            std::string::npos)
      << passOne;
  EXPECT_NE(passOne.find("mv -f \"$partial\" \"$solution\""), std::string::npos) << passOne;
  EXPECT_NE(frames.find("#SBATCH --array=0-2%3\n"), std::string::npos) << frames;
  EXPECT_NE(frames.find("  '1-2'  # task 0\n  '3-4'  # task 1\n  '5'  # task 2\n)\n"), std::string::npos) << frames;
  // The frames get the render options but not --particles (they load the solution).
  const size_t exec = frames.find("\nexec ");
  ASSERT_NE(exec, std::string::npos) << frames;
  const std::string task = frames.substr(exec);
  EXPECT_EQ(task.find("--particles"), std::string::npos) << task;
  EXPECT_NE(task.find(" render " + scene + " -o '" + (dir / "out" / "t.####.exr").string() +
                      "' --method final --spp 2 --resolution 8x8 --seed 7 --pass1 " + shared + "/tiny.pass1-"),
            std::string::npos)
      << task;
  EXPECT_NE(task.find(".tp1 --frames \"${chunks[$SLURM_ARRAY_TASK_ID]}\" --threads \"${SLURM_CPUS_ON_NODE:-1}\"\n"),
            std::string::npos)
      << task;
  EXPECT_NE(r.out.find("dry run: sbatch --parsable --mem=1G " + shared + "/tiny.pass1.sbatch\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("dry run: sbatch --parsable --mem=1G --dependency=afterok:PASS1_JOB " + shared +
                       "/tiny.frames.sbatch\n"),
            std::string::npos)
      << r.out;
}

TEST(CliFarm, SubmitsPassOneThenTheFramesAfterItAndPrintsTheJobIds) {
  const fs::path dir = farmFolder("farm-submit");
  const CommandResult r = farmWithFakeSlurm(dir, kFarm + " --sbatch-arg=--mem=1G");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<std::string> out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  EXPECT_EQ(out[0].rfind("pass1 job 42: " + (dir / "shared" / "tiny.pass1.sbatch").string() + ", writes ", 0), 0u)
      << r.out;
  EXPECT_EQ(out[1], "frames job 43: " + (dir / "shared" / "tiny.frames.sbatch").string() +
                        ", 3 tasks (5 frames, 2 per task), after job 42 succeeds");
  const std::string shared = (dir / "shared").string();
  EXPECT_EQ(lines(readText(dir / "calls.txt")),
            (std::vector<std::string>{"sbatch --parsable --mem=1G " + shared + "/tiny.pass1.sbatch",
                                      "sbatch --parsable --mem=1G --dependency=afterok:42 " + shared +
                                          "/tiny.frames.sbatch"}));

  // Submitted again once pass 1 has written its solution: no second pass 1.
  const std::string solution = out[0].substr(out[0].find(", writes ") + 9);
  std::ofstream(solution) << "a finished solution";
  const CommandResult again = farmWithFakeSlurm(dir, kFarm + " --sbatch-arg=--mem=1G");
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(lines(again.out)[0], "pass1: " + solution + " exists (an earlier submission made it): no pass-1 job");
  EXPECT_EQ(lines(again.out)[1].rfind("frames job 44: ", 0), 0u) << again.out;
  EXPECT_EQ(lines(readText(dir / "calls.txt")).back(), "sbatch --parsable --mem=1G " + shared + "/tiny.frames.sbatch");
}

// The scripts run as Slurm would run them (bash, with the variables sbatch sets), without a
// cluster: pass 1 moves its solution into place only when it succeeds, and skips one that
// exists; a task renders its chunk from it.
TEST(CliFarm, TheScriptsWriteTheSolutionOnlyOnSuccessAndRenderEachTasksChunk) {
  const fs::path dir = farmFolder("farm-scripts");
  const CommandResult dry = farmWithFakeSlurm(dir, kFarm + " --dry-run");
  ASSERT_EQ(dry.exitCode, 0) << dry.err;
  const fs::path shared = dir / "shared";
  auto runScript = [&](const std::string& script, const std::string& variables) {
    return std::system(("cd '" + dir.string() + "' && env " + variables + " bash '" + (shared / script).string() +
                        "' > script.out 2>&1 < /dev/null").c_str());
  };
  auto hidden = [&] {
    std::set<std::string> names;
    for (const std::string& name : filesIn(shared))
      if (name[0] == '.') names.insert(name);
    return names;
  };
  auto solutions = [&] {
    std::set<std::string> names;
    for (const std::string& name : filesIn(shared))
      if (name.size() > 4 && name.substr(name.size() - 4) == ".tp1") names.insert(name);
    return names;
  };
  // A pass 1 that fails (the scene gone) leaves no solution and no partial file.
  fs::rename(dir / "tiny.gltf", dir / "away.gltf");
  EXPECT_NE(runScript("tiny.pass1.sbatch", "SLURM_JOB_ID=7 SLURM_CPUS_ON_NODE=1"), 0);
  EXPECT_TRUE(solutions().empty()) << readText(dir / "script.out");
  EXPECT_TRUE(hidden().empty());
  fs::rename(dir / "away.gltf", dir / "tiny.gltf");
  ASSERT_EQ(runScript("tiny.pass1.sbatch", "SLURM_JOB_ID=8 SLURM_CPUS_ON_NODE=1"), 0) << readText(dir / "script.out");
  ASSERT_EQ(solutions().size(), 1u);
  EXPECT_TRUE(hidden().empty());
  ASSERT_EQ(runScript("tiny.pass1.sbatch", "SLURM_JOB_ID=9"), 0);
  EXPECT_NE(readText(dir / "script.out").find("exists (an earlier submission made it): pass 1 skipped"),
            std::string::npos);
  ASSERT_EQ(runScript("tiny.frames.sbatch", "SLURM_ARRAY_TASK_ID=1 SLURM_CPUS_ON_NODE=2"), 0)
      << readText(dir / "script.out");
  EXPECT_EQ(filesIn(dir / "out"), (std::set<std::string>{"t.0003.exr", "t.0004.exr"}));
}

// scancel sends SIGTERM to every process of the job, the shell and twopass alike: twopass
// pass 1 stops and writes what it has (exit 3), and the script removes that instead of
// moving it into place, so a resubmission computes pass 1 again rather than reading a cut one.
TEST(CliFarm, ACancelledPassOneLeavesNoSolution) {
  const fs::path dir = farmFolder("farm-pass1-cancel");
  const CommandResult dry = farmWithFakeSlurm(
      dir, "farm slurm tiny.gltf --frames 1-2 -o 'out/t.####.exr' --shared shared --particles 8000000 --dry-run");
  ASSERT_EQ(dry.exitCode, 0) << dry.err;
  const fs::path log = dir / "script.out";
  std::vector<std::string> words = {"/usr/bin/env", "SLURM_JOB_ID=11", "SLURM_CPUS_ON_NODE=1", "bash",
                                    (dir / "shared" / "tiny.pass1.sbatch").string()};
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);  // a group of its own, as slurmstepd's job
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, &attributes, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  // Bounded only against a broken build; the pass 1 asked for would run for seconds more.
  for (int polls = 0; polls < 6000 && readText(log).find("pass1 [") == std::string::npos; ++polls)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(-pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << status << "\n" << readText(log);
  EXPECT_NE(readText(log).find("twopass farm: pass 1 cancelled"), std::string::npos) << readText(log);
  EXPECT_EQ(filesIn(dir / "shared"), (std::set<std::string>{"logs", "tiny.frames.sbatch", "tiny.pass1.sbatch"}));
}

TEST(CliFarm, PathTracedFramesNeedNoPassOneJob) {
  const fs::path dir = farmFolder("farm-path");
  const CommandResult r = farmWithFakeSlurm(
      dir, "farm slurm tiny.gltf --frames 3 -o out/p.exr --method path --spp 2 --resolution 8x8");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // The shared folder by default: farm/ beside the frames.
  EXPECT_EQ(lines(r.out)[0], "frames job 42: " + (dir / "out" / "farm" / "tiny.frames.sbatch").string() +
                                 ", 1 task (1 frame, 1 per task)");
  EXPECT_EQ(readText(dir / "out" / "farm" / "tiny.frames.sbatch").find("--pass1"), std::string::npos);
}

TEST(CliFarm, AFailedFramesSubmissionCancelsItsPassOne) {
  const fs::path dir = farmFolder("farm-fail", 2);
  const CommandResult r = farmWithFakeSlurm(dir, kFarm);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("sbatch: error: Batch job submission failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("twopass: system error: sbatch did not submit the frames (exit 1)"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("cancelled pass1 job 42"), std::string::npos) << r.err;
  EXPECT_EQ(lines(readText(dir / "calls.txt")).back(), "scancel 42");
}

// `twopass farm ARGS` must fail as bad input with `message` with nothing written or submitted.
void expectRefused(const std::string& name, const std::string& arguments, const std::string& message,
                   const std::string& path = "") {
  const fs::path dir = farmFolder(name);
  const std::string environment = "PATH='" + (path.empty() ? (dir / "bin").string() + ":/usr/bin:/bin" : path) + "'";
  const CommandResult r = runTwopass(arguments, dir, environment);
  EXPECT_EQ(r.exitCode, 1) << arguments << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_EQ(filesIn(dir), (std::set<std::string>{"bin", "out", "tiny.gltf", "stdout.txt", "stderr.txt"}));
  EXPECT_TRUE(fs::is_empty(dir / "out"));
}

TEST(CliFarm, MistakesAreRefusedBeforeAnythingIsWrittenOrSubmitted) {
  const std::string common = " --shared shared --spp 2 --resolution 8x8";
  expectRefused("farm-no-scheduler", "farm tiny.gltf --frames 1-3", "expected the scheduler first (got 'tiny.gltf'");
  expectRefused("farm-backwards", "farm slurm tiny.gltf --frames 6-1 -o 'out/#.exr'" + common,
                "'6-1': the range runs backwards");
  expectRefused("farm-chunk-0", "farm slurm tiny.gltf --frames 1-6 --chunk 0 -o 'out/#.exr'" + common,
                "option --chunk: expected a whole number from 1");
  expectRefused("farm-no-frames", "farm slurm tiny.gltf -o 'out/#.exr'" + common, "no --frames given");
  expectRefused("farm-one-file", "farm slurm tiny.gltf --frames 1-6 -o out/all.exr" + common,
                "6 frames would all write it");
  expectRefused("farm-shared-file", "farm slurm tiny.gltf --frames 1-6 -o 'out/#.exr' --spp 2 --shared tiny.gltf/x",
                "farm-shared-file/tiny.gltf' is not a folder");
  expectRefused("farm-no-sbatch", "farm slurm tiny.gltf --frames 1-6 -o 'out/#.exr'" + common,
                "sbatch not found on PATH", "/nonexistent");
  expectRefused("farm-time-limit", "farm slurm tiny.gltf --frames 1-6 -o 'out/#.exr' --time-limit 1h" + common,
                "option --time-limit: expected minutes, HH:MM:SS or D-HH:MM:SS");
  expectRefused("farm-array-arg", "farm slurm tiny.gltf --frames 1-6 -o 'out/#.exr' --sbatch-arg=--array=1" + common,
                "'--array=1' is set by twopass farm itself");
  expectRefused("farm-render-option", "farm slurm tiny.gltf --frames 1-6 -o 'out/#.exr' --method path --particles "
                                      "5000" + common,
                "option --particles needs --method");
  expectRefused("farm-no-scene", "farm slurm missing.gltf --frames 1-6 -o 'out/#.exr'" + common,
                "missing.gltf' is not a readable file");
  expectRefused("farm-output-folder", "farm slurm tiny.gltf --frames 1-6 -o 'nowhere/#.exr'" + common,
                "farm-output-folder/nowhere' does not exist");
}

}  // namespace
}  // namespace twopass::test
