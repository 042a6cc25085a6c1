#pragma once
// A small JSON value for machine-readable outputs (summary.json, benchmark results).
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace hpmseis::postproc {

class Json {
 public:
  using Object = std::vector<std::pair<std::string, Json>>;  // keeps insertion order
  using Array = std::vector<Json>;

  Json() : value_(nullptr) {}
  Json(std::nullptr_t) : value_(nullptr) {}
  Json(bool b) : value_(b) {}
  Json(double d) : value_(d) {}
  Json(int i) : value_(static_cast<double>(i)) {}
  Json(long i) : value_(static_cast<double>(i)) {}
  Json(unsigned long i) : value_(static_cast<double>(i)) {}
  Json(unsigned i) : value_(static_cast<double>(i)) {}
  Json(const char* s) : value_(std::string(s)) {}
  Json(std::string s) : value_(std::move(s)) {}
  Json(Array a) : value_(std::move(a)) {}
  Json(Object o) : value_(std::move(o)) {}

  static Json object() { return Json(Object{}); }
  static Json array() { return Json(Array{}); }

  /// Object member (inserted if absent).
  Json& operator[](const std::string& key);
  /// The members of an object (nullptr for any other value).
  const Object* members() const { return std::get_if<Object>(&value_); }
  /// Appends to an array.
  void push_back(Json v);

  /// Pretty-printed text; non-finite numbers become null.
  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int level) const;
  std::variant<std::nullptr_t, bool, double, std::string, Array, Object> value_;
};

}  // namespace hpmseis::postproc
