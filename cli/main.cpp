// `twopass`: the command-line front end. Maps errors to exit codes (core/error.h):
// 0 success, 1 bad input, 2 system error, 3 interrupted.
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "core/cancel.h"
#include "core/error.h"

namespace {

// The one piece of process-wide state: a signal handler can reach nothing else. It points
// at the token of the command being run and is only ever read by the handler.
std::atomic<twopass::CancelToken*> activeCancelToken{nullptr};

// SIGINT (Ctrl-C) and SIGTERM (what schedulers and `kill` send) alike: the current frame
// stops at its next sample pass, what is finished is written, exit code 3.
extern "C" void onInterrupt(int signal) {
  if (twopass::CancelToken* token = activeCancelToken.load()) token->cancel();
  // A second one ends the process at once.
  std::signal(signal, SIG_DFL);
}

int dispatch(const std::string& command, const std::vector<std::string>& args, twopass::CancelToken& cancel) {
  using namespace twopass::cli;
  if (command == "render") return runRender(parseRenderOptions(args), cancel);
  if (command == "pass1") return runPassOne(parsePassOneOptions(args), cancel);
  if (command == "info") return runInfo(parseInfoOptions(args));
  if (command == "compare") return runCompare(parseCompareOptions(args));
  if (command == "farm") return runFarm(args);
  if (command == "report") return runReport(parseReportOptions(args));
  if (command == "help" || command == "--help" || command == "-h") {
    std::cout << usage();
    return twopass::kExitOk;
  }
  throw twopass::InputError("unknown command '" + command + "'\n" + usage());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << twopass::cli::usage();
    return twopass::kExitBadInput;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  twopass::CancelToken cancel;
  activeCancelToken.store(&cancel);
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
  // Past a file-size limit (ulimit -f, a farm's quota) the kernel would kill the process with
  // SIGXFSZ in the middle of a write, leaving the temporary file behind; ignored, the write
  // fails with EFBIG and takes the ordinary path: an error, exit 2, the temporary removed.
  std::signal(SIGXFSZ, SIG_IGN);
  int code = twopass::kExitSystemError;
  try {
    code = dispatch(command, args, cancel);
  } catch (const twopass::InputError& error) {
    std::cerr << "twopass: error: " << error.what() << "\n";
    code = twopass::kExitBadInput;
  } catch (const twopass::SystemError& error) {
    std::cerr << "twopass: system error: " << error.what() << "\n";
    code = twopass::kExitSystemError;
  } catch (const std::bad_alloc&) {
    std::cerr << "twopass: system error: out of memory\n";
    code = twopass::kExitSystemError;
  } catch (const std::exception& error) {
    std::cerr << "twopass: system error: " << error.what() << "\n";
    code = twopass::kExitSystemError;
  }
  activeCancelToken.store(nullptr);
  return code;
}
