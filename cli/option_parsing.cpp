#include "cli/option_parsing.h"

#include <cctype>
#include <cmath>

namespace twopass::cli::option_parsing {

std::string formatWhole(uint64_t value) {
  std::string text = std::to_string(value);
  for (size_t at = text.size(); value >= 10000 && at > 3; at -= 3) text.insert(at - 3, 1, ',');
  return text;
}

std::string joined(const std::vector<std::string>& items, const std::string& separator,
                   const std::string& lastSeparator) {
  std::string text;
  for (size_t k = 0; k < items.size(); ++k)
    text += (k == 0 ? "" : k + 1 == items.size() && !lastSeparator.empty() ? lastSeparator : separator) + items[k];
  return text;
}

uint64_t parseWhole(const WholeRange& range, const std::string& flag, const std::string& text) {
  uint64_t value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || ptr != end || value < range.minimum || value > range.maximum)
    throw InputError("option " + flag + ": expected a whole number from " + std::to_string(range.minimum) + " to " +
                     std::to_string(range.maximum) + ", got '" + text + "'");
  return value;
}

double parseReal(const RealRange& range, bool single, const std::string& flag, const std::string& text) {
  double value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, error] = std::from_chars(text.data(), end, value);
  const auto stored = [single](double x) { return single ? double(float(x)) : x; };
  if (error != std::errc() || ptr != end || !std::isfinite(value) || !(stored(value) >= stored(range.minimum)) ||
      !(stored(value) <= stored(range.maximum))) {
    const auto shown = [single](double x) { return single ? formatNumber(float(x)) : formatNumber(x); };
    throw InputError("option " + flag + ": expected a number from " + shown(range.minimum) + " to " +
                     shown(range.maximum) + ", got '" + text + "'");
  }
  return value;
}

uint64_t parseMemorySize(const std::string& flag, const std::string& text) {
  double value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, error] = std::from_chars(text.data(), end, value);
  std::string unit(ptr, end);
  if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
  if (unit.size() == 2 && unit[1] == 'i') unit.pop_back();
  const std::string units = "KMGT";
  const size_t power = unit.empty() ? 0 : unit.size() == 1 ? units.find(char(std::toupper(unit[0]))) + 1 : 0;
  const double bytes = value * std::pow(1024.0, double(power));
  if (error != std::errc() || ptr == text.data() || (!unit.empty() && power == 0) || !std::isfinite(bytes) ||
      !(bytes >= double(1 << 20)) || !(bytes <= std::pow(1024.0, 5)))
    throw InputError("option " + flag + ": expected a size from 1M to 1024T (bytes, or a number with K, M, G or T, "
                     "e.g. 2G), got '" + text + "'");
  return uint64_t(bytes);
}

void parseResolution(const std::string& flag, const std::string& text, OptionValue& value) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos) throw InputError("option " + flag + ": expected WxH (e.g. 640x480), got '" + text + "'");
  value.width = int(parseWhole({1, kMaxImageSide}, flag, text.substr(0, x)));
  value.height = int(parseWhole({1, kMaxImageSide}, flag, text.substr(x + 1)));
  checkResolution(value.width, value.height);
}

}  // namespace twopass::cli::option_parsing
