#include "core/common/json_io.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/input_file.h"

namespace geomatch {

nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadInputFile(path, kMaxTextInputBytes);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Turn the parser's byte offset into a line number for the message.
    const size_t upto = std::min<size_t>(e.byte, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + upto, '\n');
    ThrowFileError(path, "invalid JSON at line " + std::to_string(line));
  } catch (const nlohmann::json::exception& e) {
    ThrowFileError(path, std::string("invalid JSON: ") + e.what());
  }
}

void WriteJsonFileAtomically(const std::filesystem::path& path, const nlohmann::json& value,
                             int indent) {
  WriteTextAtomically(path, value.dump(indent) + "\n");
}

std::vector<float> JsonFloats(const nlohmann::json& v) {
  if (!v.is_array()) throw JsonValueError("expected a list of numbers, got " + std::string(v.type_name()));
  std::vector<float> out;
  out.reserve(v.size());
  for (const auto& x : v) {
    if (!x.is_number()) throw JsonValueError("expected a number, got " + std::string(x.type_name()));
    const double d = x.get<double>();
    if (!std::isfinite(d) || std::abs(d) > std::numeric_limits<float>::max()) {
      throw JsonValueError("number " + x.dump() + " is not a finite float");
    }
    out.push_back(static_cast<float>(d));
  }
  return out;
}

}  // namespace geomatch
