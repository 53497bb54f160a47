// The option tables of cli/options.h, from which parsing, validation and --help are made:
// every default --help shows is the settings' own, every numeric range refuses the value just
// outside it naming the option (and accepts the bounds its message names), options of some
// methods refuse the others, unknown flags fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>

#include "cli/options.h"
#include "core/error.h"
#include "firstpass_image/firstpass_image.h"
#include "pass1_solution/pass1_settings.h"
#include "pass2_gather/pass2_settings.h"
#include "path_tracer/path_tracer_settings.h"
#include "render/two_pass_budget.h"

namespace twopass::cli {
namespace {

using Args = std::vector<std::string>;

// The text of `flag`'s entry in usage(): its help, continuation lines joined.
std::string helpOf(const std::string& flag) {
  std::istringstream lines(usage());
  std::string line, entry;
  bool inEntry = false;
  while (std::getline(lines, line)) {
    const bool continuation = line.rfind("      ", 0) == 0;
    if (inEntry && continuation) {
      entry += ' ';
      entry.append(line, line.find_first_not_of(' '));
    } else if (inEntry) {
      break;
    } else if (line.rfind("  " + flag + " ", 0) == 0 || line.rfind("  " + flag + ",", 0) == 0) {
      inEntry = true;
      entry = line;
    }
  }
  return entry;
}

// The first "default X" (or "default: X") of `flag`'s help.
std::string defaultOf(const std::string& flag) {
  const std::string help = helpOf(flag);
  std::smatch match;
  EXPECT_TRUE(std::regex_search(help, match, std::regex(R"(default:? ([0-9][0-9.e+\-,]*|[a-z]+))"))) << help;
  std::string value = match.size() > 1 ? match[1].str() : "";
  std::erase(value, ',');
  return value;
}

template <typename Parse>
std::string refusal(Parse parse, const Args& args) {
  try {
    parse(args);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

std::string joined(const Args& args) {
  std::string text;
  for (const auto& arg : args) text += " " + arg;
  return text;
}

// The value as text that reads back exactly (%.17g), or nudged out of range by `direction`.
std::string realText(double bound, int direction = 0) {
  const double step = bound != 0 ? std::abs(bound) * 1e-3 : 1e-6;
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", bound + direction * step);
  return text;
}

std::string firstMethodOf(MethodSet methods) {
  for (const RenderMethod& method : renderMethods())
    if (methods & method.options) return std::string(method.name);
  return "";
}

const auto parseRender = [](const Args& args) { return parseRenderOptions(args); };

TEST(OptionsTable, HelpShowsTheSettingsDefaults) {
  const Pass2Settings gather;
  const Pass1Settings pass1;
  EXPECT_EQ(std::stof(defaultOf("--alpha")), gather.alpha);
  EXPECT_EQ(std::stof(defaultOf("--short-ray")), gather.shortRayFactor);
  EXPECT_EQ(std::stof(defaultOf("--link-standin")), gather.linkStandInSolidAngle);
  EXPECT_EQ(std::stof(defaultOf("--eps")), pass1.eps);
  EXPECT_EQ(std::stof(defaultOf("--min-area")), pass1.minAreaFraction);
  EXPECT_EQ(std::stoull(defaultOf("--particles")), pass1.particles);
  EXPECT_EQ(std::stoull(defaultOf("--seed")), RenderOptions{}.seed);
  EXPECT_EQ(std::stoull(defaultOf("--seed")), PassOneCommandOptions{}.seed);
  EXPECT_EQ(std::stoi(defaultOf("--max-depth")), RenderOptions{}.maxDepth);
  EXPECT_EQ(std::stoi(defaultOf("--resolution")), kDefaultImageWidth);
  const auto onOff = [](bool on) { return on ? "on" : "off"; };
  EXPECT_EQ(defaultOf("--mirror-light"), onOff(gather.mirrorLight));
  EXPECT_EQ(defaultOf("--adaptive-mixture"), onOff(gather.adaptiveShare));
  EXPECT_EQ(defaultOf("--glass-light"), onOff(gather.glassLight));
  EXPECT_EQ(defaultOf("--roulette-cv"), onOff(gather.rouletteControlVariate));
  EXPECT_EQ(defaultOf("--caustic-standin"), onOff(gather.causticStandIn));
  EXPECT_EQ(defaultOf("--shading"), RenderOptions{}.smoothShading ? "smooth" : "flat");
  EXPECT_EQ(defaultOf("--method"), RenderOptions{}.method);

  std::smatch match;
  const std::string spp = helpOf("--spp");
  ASSERT_TRUE(std::regex_search(spp, match, std::regex(R"(path (\d+), final/guided (\d+), firstpass (\d+))"))) << spp;
  EXPECT_EQ(std::stoi(match[1]), PathTracerSettings{}.samplesPerPixel);
  EXPECT_EQ(std::stoi(match[2]), gather.samplesPerPixel);
  EXPECT_EQ(std::stoi(match[3]), FirstPassImageSettings{}.samplesPerPixel);
  const std::string share = helpOf("--pass1-share");
  ASSERT_TRUE(std::regex_search(share, match, std::regex(R"(final ([0-9.]+), guided ([0-9.]+))"))) << share;
  EXPECT_EQ(std::stod(match[1]), TwoPassBudget::kFinalShare);
  EXPECT_EQ(std::stod(match[2]), TwoPassBudget::kGuidedShare);
}

TEST(OptionsTable, HelpListsEveryOptionWithItsDefault) {
  for (const auto& spec : renderOptionTable()) {
    const std::string help = helpOf(spec.names[0]);
    ASSERT_FALSE(help.empty()) << spec.names[0] << " is not in --help";
    for (const auto& name : spec.names) EXPECT_NE(help.find(name), std::string::npos) << name;
    if (!spec.defaultShown.empty()) {
      EXPECT_TRUE(help.find("default " + spec.defaultShown) != std::string::npos ||
                  help.find("default: " + spec.defaultShown) != std::string::npos)
          << help;
    }
  }
  const std::string text = usage();
  for (const auto& spec : passOneOptionTable()) EXPECT_NE(text.find(spec.names[0]), std::string::npos);
  for (const auto& spec : infoOptionTable()) EXPECT_NE(text.find(spec.names[0]), std::string::npos);
  for (const auto& spec : compareOptionTable()) EXPECT_NE(text.find(spec.names[0]), std::string::npos);
  for (const auto& spec : reportOptionTable()) EXPECT_NE(text.find(spec.names[0]), std::string::npos);
  // What --help listed before the tables.
  for (const char* flag :
       {"--method", "--camera", "--spp", "--time", "--threads", "--resolution", "--seed", "--max-depth", "-o",
        "--view", "--exposure", "--ocio-config", "--allow-external-files", "--quiet", "--pass1", "--particles",
        "--eps", "--min-area", "--shading", "--preview-every", "--alpha", "--short-ray", "--mirror-light",
        "--glass-light", "--roulette-cv", "--link-standin", "--caustic-standin", "--pass1-share", "--element-size",
        "--unshot", "--ambient"})
    EXPECT_NE(text.find(std::string("  ") + flag), std::string::npos) << flag;
  EXPECT_NE(text.find("[--json]"), std::string::npos);
}

// Refused naming the flag; then the bounds the message names are accepted as written.
template <typename Parse>
void expectRangeHolds(Parse parse, const Args& prefix, const std::string& flag, const std::string& outside) {
  Args args = prefix;
  args.insert(args.end(), {flag, outside});
  const std::string message = refusal(parse, args);
  ASSERT_NE(message.find("option " + flag + ":"), std::string::npos) << joined(args) << ": " << message;
  std::smatch bounds;
  ASSERT_TRUE(std::regex_search(message, bounds, std::regex("from (\\S+) to (\\S+),"))) << message;
  for (const std::string& bound : {bounds[1].str(), bounds[2].str()}) {
    args.back() = bound;
    EXPECT_EQ(refusal(parse, args), "") << joined(args);
  }
}

template <typename Options>
Args withValidValue(const OptionSpec<Options>& spec);

// The option `spec` needs (OptionSpec::needs) with a valid value; none when it needs none.
template <typename Options>
Args withNeeded(const OptionTable<Options>& table, const OptionSpec<Options>& spec) {
  if (spec.needs.empty()) return {};
  const auto needed = std::ranges::find_if(table, [&](const auto& other) { return other.names[0] == spec.needs; });
  EXPECT_NE(needed, table.end()) << spec.names[0] << " needs the unknown " << spec.needs;
  return needed == table.end() ? Args{} : withValidValue(*needed);
}

template <typename Options, typename Parse>
void expectEveryRangeHolds(const OptionTable<Options>& table, Parse parse, const Args& prefix,
                           bool withMethod) {
  for (const auto& spec : table) {
    const std::string& flag = spec.names[0];
    Args start = prefix;
    if (withMethod) start.insert(start.end(), {"--method", firstMethodOf(spec.methods)});
    for (const auto& arg : withNeeded(table, spec)) start.push_back(arg);
    if (spec.kind == ValueKind::Whole) {
      if (spec.whole.minimum > 0) expectRangeHolds(parse, start, flag, std::to_string(spec.whole.minimum - 1));
      if (spec.whole.maximum < UINT64_MAX) expectRangeHolds(parse, start, flag, std::to_string(spec.whole.maximum + 1));
      expectRangeHolds(parse, start, flag, "-1");
    } else if (spec.kind == ValueKind::Real || spec.kind == ValueKind::Float) {
      expectRangeHolds(parse, start, flag, realText(spec.real.minimum, -1));
      expectRangeHolds(parse, start, flag, realText(spec.real.maximum, +1));
    }
  }
}

TEST(OptionsTable, EveryNumericRangeRefusesTheValueJustOutsideNamingTheFlag) {
  expectEveryRangeHolds(renderOptionTable(), parseRender, {}, true);
  expectEveryRangeHolds(
      passOneOptionTable(), [](const Args& args) { return parsePassOneOptions(args); }, {"scene.gltf", "-o", "x.tp1"},
      false);
  for (const char* size : {"0x8", "8x0", "65537x8", "8x65537", "8", "8x8x"})
    EXPECT_NE(refusal(parseRender, {"--resolution", size}).find("--resolution"), std::string::npos) << size;
  EXPECT_EQ(refusal(parseRender, {"--resolution", "65536x1"}), "");
}

TEST(OptionsTable, AlphaTakesItsRangeFromThePass2Settings) {
  EXPECT_EQ(parseRenderOptions({"--alpha", "0.001"}).alpha, Pass2Settings::kMinAlpha);
  EXPECT_EQ(parseRenderOptions({"--alpha", "1"}).alpha, 1.0f);
  EXPECT_EQ(refusal(parseRender, {"--alpha", "x"}), "option --alpha: expected a number from 0.001 to 1, got 'x'");
  EXPECT_EQ(refusal(parseRender, {"--alpha", "0.000999"}),
            "option --alpha: expected a number from 0.001 to 1, got '0.000999'");
}

TEST(OptionsTable, NumbersMustBeTheWholeString) {
  for (const Args& args : {Args{"--spp", "12abc"}, Args{"--alpha", "0.5x"}, Args{"--alpha", ""},
                           Args{"--alpha", " 0.5"}, Args{"--seed", "1.5"}, Args{"--time", "nan"},
                           Args{"--time", "inf"}, Args{"--exposure", "1e999"}})
    EXPECT_NE(refusal(parseRender, args).find("option " + args[0] + ":"), std::string::npos) << joined(args);
}

// A valid value of `spec`, for the method checks.
template <typename Options>
Args withValidValue(const OptionSpec<Options>& spec) {
  const std::string& flag = spec.names[0];
  switch (spec.kind) {
    case ValueKind::Switch: return {flag};
    case ValueKind::Whole: return {flag, std::to_string(spec.whole.minimum)};
    case ValueKind::Real:
    case ValueKind::Float: return {flag, realText(spec.real.minimum)};
    case ValueKind::Choice: return {flag, spec.choices.back()};
    case ValueKind::Resolution: return {flag, "8x8"};
    default: return {flag, spec.example.empty() ? "x" : spec.example};
  }
}

TEST(OptionsTable, MethodSpecificOptionsRefuseOtherMethods) {
  int checked = 0;
  for (const auto& spec : renderOptionTable()) {
    for (const char* method : {"final", "guided", "firstpass", "path"}) {
      Args args = {"--method", method};
      for (const auto& arg : withNeeded(renderOptionTable(), spec)) args.push_back(arg);
      for (const auto& arg : withValidValue(spec)) args.push_back(arg);
      const std::string message = refusal(parseRender, args);
      if (spec.methods & methodFromName(method)) {
        EXPECT_EQ(message, "") << joined(args);
      } else {
        ++checked;
        EXPECT_NE(message.find("option " + spec.names[0] + " needs"), std::string::npos) << joined(args) << ": "
                                                                                          << message;
        EXPECT_NE(message.find("--method"), std::string::npos) << message;
      }
    }
    if (spec.tunesComputedPass1) {
      Args args = {"--method", firstMethodOf(spec.methods), "--pass1", "x.tp1"};
      for (const auto& arg : withValidValue(spec)) args.push_back(arg);
      const std::string message = refusal(parseRender, args);
      EXPECT_NE(message.find(spec.names[0]), std::string::npos) << joined(args) << ": " << message;
      EXPECT_NE(message.find("--pass1"), std::string::npos) << message;
    }
  }
  EXPECT_GT(checked, 10);
  // As before the tables: the method may come after the option.
  EXPECT_NE(refusal(parseRender, {"--alpha", "0.5", "--method", "path"}).find("--alpha"), std::string::npos);
  EXPECT_NE(refusal(parseRender, {"--link-standin", "0.1", "--method", "guided"}).find("--link-standin"),
            std::string::npos);
}

TEST(OptionsTable, UnknownFlagsAreRefused) {
  for (const char* flag : {"--frobnicate", "-x", "--alpha=0.5", "--"}) {
    const std::string unknown = std::string("unknown option '") + flag + "'";
    EXPECT_NE(refusal(parseRender, {flag}).find("twopass render: " + unknown), std::string::npos) << flag;
    EXPECT_NE(refusal([](const Args& a) { return parsePassOneOptions(a); }, {"s.gltf", "-o", "x.tp1", flag})
                  .find("twopass pass1: " + unknown),
              std::string::npos);
    EXPECT_NE(refusal([](const Args& a) { return parseInfoOptions(a); }, {"s.gltf", flag}).find(unknown),
              std::string::npos);
    EXPECT_NE(refusal([](const Args& a) { return parseCompareOptions(a); }, {"a.exr", "b.exr", flag}).find(unknown),
              std::string::npos);
  }
  // Options of one command are not another's.
  EXPECT_NE(refusal([](const Args& a) { return parsePassOneOptions(a); }, {"s.gltf", "-o", "x.tp1", "--alpha", "0.5"})
                .find("unknown option '--alpha'"),
            std::string::npos);
  EXPECT_NE(refusal(parseRender, {"--seed"}).find("option --seed needs a value"), std::string::npos);
}

TEST(OptionsTable, ValuesReachTheOptions) {
  const RenderOptions render = parseRenderOptions({"scene.gltf", "--method", "guided", "--spp", "8", "-o", "a.exr",
                                                   "--output", "b.png", "--camera", "all", "--resolution", "32x24",
                                                   "--mirror-light", "off", "--adaptive-mixture", "on", "--eps",
                                                   "1e-3", "-q", "--pass1-share",
                                                   "0.5", "--seed", "18446744073709551615"});
  EXPECT_EQ(render.scene, "scene.gltf");
  EXPECT_EQ(render.method, "guided");
  EXPECT_EQ(render.samplesPerPixel, 8);
  EXPECT_EQ(render.outputs.size(), 2u);
  EXPECT_EQ(render.cameras, Args{"all"});
  EXPECT_EQ(render.width, 32);
  EXPECT_EQ(render.height, 24);
  EXPECT_EQ(render.mirrorLight, false);
  EXPECT_EQ(render.adaptiveShare, true);
  EXPECT_EQ(render.pass1.eps, 1e-3f);
  EXPECT_TRUE(render.quiet);
  EXPECT_EQ(render.pass1TimeShare, 0.5);
  EXPECT_EQ(render.seed, UINT64_MAX);
  const PassOneCommandOptions pass1 =
      parsePassOneOptions({"s.gltf", "-o", "x.tp1", "--particles", "5000", "--time", "2", "--threads", "3"});
  EXPECT_EQ(pass1.pass1.particles, 5000u);
  EXPECT_EQ(pass1.timeBudgetSeconds, 2.0);
  EXPECT_EQ(pass1.threads, 3);
  EXPECT_TRUE(parseCompareOptions({"a.exr", "b.exr", "--json"}).json);
  EXPECT_TRUE(parseInfoOptions({"s.gltf", "--allow-external-files"}).allowExternalFiles);
}

}  // namespace
}  // namespace twopass::cli
