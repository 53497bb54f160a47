// The value parsing behind cli/options.cpp's option tables: numbers, ranges, sizes and
// resolutions read from the command line with messages naming the option, and the generic
// table walk that applies them to an options struct.
#pragma once

#include <array>
#include <charconv>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "cli/options.h"
#include "core/error.h"

namespace twopass::cli::option_parsing {

constexpr int kMaxImageSide = 65536;

// Shortest text that reads back as the same value, exponents without padding ("5e-4").
template <typename Number>
std::string formatNumber(Number value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  const size_t e = text.find('e');  // to_chars writes "e+07", "e-04": two digits at least
  if (e == std::string::npos) return text;
  if (text[e + 1] == '+') text.erase(e + 1, 1);
  const size_t firstDigit = text[e + 1] == '-' ? e + 2 : e + 1;
  if (text[firstDigit] == '0') text.erase(firstDigit, 1);
  return text;
}

// Large defaults grouped by thousands ("1,000,000"), as a reader counts them.
std::string formatWhole(uint64_t value);

// joined({"a", "b", "c"}, ", ", " or "): "a, b or c"
std::string joined(const std::vector<std::string>& items, const std::string& separator,
                   const std::string& lastSeparator = "");

uint64_t parseWhole(const WholeRange& range, const std::string& flag, const std::string& text);
// A value stored in a float (`single`) is checked as that float against its bounds as floats,
// so that bounds like Pass2Settings::kMinAlpha are accepted when typed as they are shown.
double parseReal(const RealRange& range, bool single, const std::string& flag, const std::string& text);

// "512M", "2G", "1.5G", "300000000": bytes, or K, M, G, T (powers of 1024, "KiB"... too),
// from 1 MiB to 1 PiB.
uint64_t parseMemorySize(const std::string& flag, const std::string& text);

// WxH, each side from 1 to kMaxImageSide, the product checked by checkResolution.
void parseResolution(const std::string& flag, const std::string& text, OptionValue& value);

template <typename Options>
size_t parseChoice(const OptionSpec<Options>& spec, const std::string& flag, const std::string& text) {
  for (size_t k = 0; k < spec.choices.size(); ++k)
    if (text == spec.choices[k]) return k;
  throw InputError("option " + flag + ": expected " + joined(spec.choices, ", ", " or ") + ", got '" + text + "'");
}

template <typename Options>
OptionValue parseValue(const OptionSpec<Options>& spec, const std::string& flag, const std::string& text) {
  OptionValue value{.text = text};
  switch (spec.kind) {
    case ValueKind::Whole: value.whole = parseWhole(spec.whole, flag, text); break;
    case ValueKind::Real:
    case ValueKind::Float: value.real = parseReal(spec.real, spec.kind == ValueKind::Float, flag, text); break;
    case ValueKind::Choice: value.choice = parseChoice(spec, flag, text); break;
    case ValueKind::Resolution: parseResolution(flag, text, value); break;
    case ValueKind::Switch: case ValueKind::Text: case ValueKind::Path: case ValueKind::List: break;
  }
  return value;
}

template <typename Options>
struct ParsedArguments {
  std::vector<std::string> positional;
  std::vector<const OptionSpec<Options>*> given;  // in command-line order
};

// Applies every option of `table` found in `args`; the rest are positional unless they look
// like a flag.
template <typename Options>
ParsedArguments<Options> parseArguments(const std::string& command, const OptionTable<Options>& table,
                                        const std::vector<std::string>& args, Options& options) {
  ParsedArguments<Options> parsed;
  for (size_t k = 0; k < args.size(); ++k) {
    const std::string& arg = args[k];
    const auto spec = std::ranges::find_if(table, [&](const auto& s) { return std::ranges::count(s.names, arg) > 0; });
    if (spec == table.end()) {
      if (!arg.empty() && arg[0] == '-')
        throw InputError("twopass " + command + ": unknown option '" + arg + "' (see twopass --help)");
      parsed.positional.push_back(arg);
      continue;
    }
    OptionValue value;
    if (spec->kind != ValueKind::Switch) {
      if (k + 1 == args.size()) throw InputError("option " + arg + " needs a value");
      value = parseValue(*spec, arg, args[++k]);
    }
    spec->set(options, value);
    parsed.given.push_back(&*spec);
  }
  return parsed;
}

// Stores an option's value in a field of its type: bool (a Switch given, or a Choice's first
// word), number, text or path; into an optional, or added to a vector.
template <typename Field>
void store(Field& field, const OptionValue& value) {
  if constexpr (std::is_same_v<Field, bool>) field = value.choice == 0;
  else if constexpr (std::is_floating_point_v<Field>) field = Field(value.real);
  else if constexpr (std::is_integral_v<Field>) field = Field(value.whole);
  else field = Field(value.text);
}
template <typename Field>
void store(std::optional<Field>& field, const OptionValue& value) { store(field.emplace(), value); }
template <typename Field>
void store(std::vector<Field>& field, const OptionValue& value) { store(field.emplace_back(), value); }

template <typename Options, typename Field>
std::function<void(Options&, const OptionValue&)> assign(Field Options::*field) {
  return [field](Options& options, const OptionValue& value) { store(options.*field, value); };
}

}  // namespace twopass::cli::option_parsing
