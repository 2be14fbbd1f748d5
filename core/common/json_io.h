#pragma once
// JSON files with errors that name the file (and line, where the parser knows it).
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace geomatch {

nlohmann::json ReadJsonFile(const std::filesystem::path& path);
void WriteJsonFileAtomically(const std::filesystem::path& path, const nlohmann::json& value,
                             int indent = 2);

// What JsonInteger and JsonFloats throw: a nlohmann::json::exception, so the readers' handlers that name the
// file and the field catch it like the library's own.
class JsonValueError : public nlohmann::json::exception {
 public:
  explicit JsonValueError(const std::string& what) : nlohmann::json::exception(0, what.c_str()) {}
};

// An integer of an input file, as T. nlohmann's get<int>() converts a float such as 2.3e23
// without a range check (undefined behaviour, found by fuzzing), so every integer read from
// outside input goes through this: a JSON integer within T's range, else JsonValueError.
template <typename T>
T JsonInteger(const nlohmann::json& v) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<nlohmann::json::number_unsigned_t>();
    if (std::in_range<T>(u)) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const auto i = v.get<nlohmann::json::number_integer_t>();
    if (std::in_range<T>(i)) return static_cast<T>(i);
  } else {
    throw JsonValueError("expected an integer, got " + std::string(v.type_name()) + " " + v.dump().substr(0, 40));
  }
  throw JsonValueError("integer " + v.dump() + " is out of range");
}
template <typename T>
std::vector<T> JsonIntegers(const nlohmann::json& v) {
  if (!v.is_array()) throw JsonValueError("expected a list of integers, got " + std::string(v.type_name()));
  std::vector<T> out;
  for (const auto& x : v) out.push_back(JsonInteger<T>(x));
  return out;
}
// Numbers of an input file as floats: each finite and within float's range (a double beyond it
// converts to float with undefined behaviour), else JsonValueError.
std::vector<float> JsonFloats(const nlohmann::json& v);

}  // namespace geomatch
