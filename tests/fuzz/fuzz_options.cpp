// libFuzzer harness: the command-line parsers (cli/options.h). An input is the arguments
// after `twopass`, separated by NUL bytes; the first picks the parser as main() does.
// Bad options must end in InputError; anything else is a finding.
#include <cstdint>
#include <string>
#include <vector>

#include "cli/options.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args(1);
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0)
      args.emplace_back();
    else
      args.back() += char(data[i]);
  }
  const std::string command = args.front();
  args.erase(args.begin());
  using namespace twopass::cli;
  try {
    if (command == "render")
      (void)parseRenderOptions(args);
    else if (command == "pass1")
      (void)parsePassOneOptions(args);
    else if (command == "info")
      (void)parseInfoOptions(args);
    else if (command == "compare")
      (void)parseCompareOptions(args);
  } catch (const twopass::InputError&) {
  }
  return 0;
}
