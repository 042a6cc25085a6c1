#include "cli/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

#include "cli/scene_keys.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "solver/hpm/stabiliser.hpp"

namespace hpmseis::app {
namespace {

/// Parsing context: file name and the keys set on the command line.
struct Context {
  std::string file;
  std::map<std::string, std::string> overridden;  // dotted key -> "--set key=value"
  std::map<std::string, KeyOrigin>* origins = nullptr;
  std::vector<std::string>* warnings = nullptr;  ///< Scene::warnings

  std::string where(const std::string& key, const toml::node* node) const {
    // An override of this key or of a table containing it.
    for (auto it = overridden.begin(); it != overridden.end(); ++it)
      if (key == it->first || key.rfind(it->first + ".", 0) == 0) return it->second;
    if (node && node->source().begin.line > 0)
      return strprintf("%s:%u:%u", file.c_str(), node->source().begin.line,
                       node->source().begin.column);
    return file;
  }
  [[noreturn]] void fail(const std::string& key, const toml::node* node,
                         const std::string& what) const {
    throw InputError(where(key, node) + ": " + key + ": " + what);
  }
  /// As fail(), located at the key itself (for unknown keys): its line in the file, else the
  /// --set that set it or created the table it names (--set foo.bar=1 for the key foo).
  [[noreturn]] void fail_at_key(const std::string& key, const toml::key& k,
                                const std::string& what) const {
    std::string at = where(key, nullptr);
    if (overridden.count(key) == 0 && k.source().begin.line > 0)
      at = strprintf("%s:%u:%u", file.c_str(), k.source().begin.line, k.source().begin.column);
    else if (at == file)
      for (const auto& [set_key, set_text] : overridden)
        if (set_key.rfind(key + ".", 0) == 0) at = set_text;
    throw InputError(at + ": " + key + ": " + what);
  }
};

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

/// Reads the keys of one table; finish() rejects keys nobody asked for.
class TableReader {
 public:
  /// `schema` names the table in the key table (scene_keys.hpp): "" for the top level,
  /// "material" for every [[material]]. Every key of the table must be listed there; a key
  /// that is not is an error before any key is read, so that a typo (`Vs`, `[particle]`) is
  /// reported as such, with the closest listed key, rather than as a missing key. Without a
  /// schema (or for a table the key table does not list) the keys read are the known ones.
  TableReader(const Context& ctx, const toml::table& table, std::string path,
              std::string display, const char* schema = nullptr)
      : ctx_(ctx), table_(table), path_(std::move(path)), display_(std::move(display)),
        schema_name_(schema ? schema : ""), schema_(schema ? keys_of(schema) : decltype(schema_){}) {
    if (schema_.empty()) return;
    std::vector<std::string> names;
    for (const SceneKey* s : schema_) names.push_back(s->key);
    for (auto&& [k, v] : table_) {
      const std::string key(k.str());
      if (std::find(names.begin(), names.end(), key) == names.end())
        unknown(k, v, names);
    }
  }

  const toml::node* node(const std::string& key) {
    if (!schema_.empty() && !find_scene_key(schema_name_, key))
      throw std::logic_error("the scene parser reads '" + join(path_, key) + "', which the key "
                             "table (cli/scene_keys.cpp) does not list; add it there and to "
                             "docs/scene.md");
    known_.push_back(key);
    const toml::node* n = table_.get(key);
    if (n && ctx_.origins) (*ctx_.origins)[join(path_, key)] = {ctx_.where(join(path_, key), n)};
    return n;
  }
  [[noreturn]] void missing(const std::string& key, const std::string& meaning) const {
    throw InputError(ctx_.where(path_, &table_) + ": " + display_ + " lacks the required key '" +
                     key + "' (" + meaning + ")");
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) {
    ctx_.fail(join(path_, key), table_.get(key), what);
  }
  /// "FILE:LINE:COL: table.key" for an error raised later, once other tables are read.
  std::string located(const std::string& key) const {
    return ctx_.where(join(path_, key), table_.get(key)) + ": " + join(path_, key);
  }
  /// A plausibility warning located like fail() (Scene::warnings).
  void warn(const std::string& key, const std::string& what) {
    if (ctx_.warnings)
      ctx_.warnings->push_back(ctx_.where(join(path_, key), table_.get(key)) + ": " +
                               join(path_, key) + ": " + what);
  }

  std::optional<double> number(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_number()) fail(key, "expected a number, found " + type_name(*n));
    const double v = n->is_integer() ? static_cast<double>(n->as_integer()->get())
                                     : n->as_floating_point()->get();
    if (!std::isfinite(v)) fail(key, "must be a finite number");
    return v;
  }
  double required_number(const std::string& key, const std::string& meaning) {
    const auto v = number(key);
    if (!v) missing(key, meaning);
    return *v;
  }
  std::optional<std::string> string(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(key, "expected a string, found " + type_name(*n));
    return n->as_string()->get();
  }
  std::optional<bool> boolean(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(key, "expected true or false, found " + type_name(*n));
    return n->as_boolean()->get();
  }
  std::optional<Vec2> vec2(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
      fail(key, "expected two numbers [x, y], found " + type_name(*n));
    auto get = [&](std::size_t k) {
      const toml::node& e = (*a)[k];
      const double v = e.is_integer() ? static_cast<double>(e.as_integer()->get())
                                      : e.as_floating_point()->get();
      if (!std::isfinite(v)) fail(key, "coordinates must be finite numbers");
      return v;
    };
    return Vec2{get(0), get(1)};
  }
  /// An array of `count` finite numbers.
  std::optional<std::vector<double>> numbers(const std::string& key, std::size_t count,
                                             const std::string& meaning) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    if (!a || a->size() != count)
      fail(key, strprintf("expected %zu numbers %s, found ", count, meaning.c_str()) +
                    (a ? strprintf("%zu element(s)", a->size()) : type_name(*n)));
    std::vector<double> out;
    for (const toml::node& e : *a) {
      if (!e.is_number()) fail(key, "expected numbers " + meaning + ", found an element " + type_name(e));
      const double v = e.is_integer() ? static_cast<double>(e.as_integer()->get())
                                      : e.as_floating_point()->get();
      if (!std::isfinite(v)) fail(key, "the numbers must be finite");
      out.push_back(v);
    }
    return out;
  }
  bool has(const std::string& key) const { return table_.get(key) != nullptr; }
  std::optional<std::vector<std::string>> strings(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "expected an array of strings, found " + type_name(*n));
    std::vector<std::string> out;
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(key, "expected an array of strings, found an element " + type_name(e));
      out.push_back(e.as_string()->get());
    }
    return out;
  }
  const toml::table* table(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(key, "expected a table [" + key + "], found " + type_name(*n));
    return n->as_table();
  }
  /// [[key]] array of tables (absent: empty).
  std::vector<const toml::table*> tables(const std::string& key) {
    const toml::node* n = node(key);
    std::vector<const toml::table*> out;
    if (!n) return out;
    if (!n->is_array_of_tables())
      fail(key, "expected one or more [[" + key + "]] tables, found " + type_name(*n));
    for (const toml::node& e : *n->as_array()) out.push_back(e.as_table());
    return out;
  }

  /// Keys nobody read are errors (with a spelling hint): keys of the key table that do not
  /// apply here (xmin in a profile domain), or every unknown key of an unlisted table.
  void finish() const {
    for (auto&& [k, v] : table_) {
      const std::string key(k.str());
      if (std::find(known_.begin(), known_.end(), key) == known_.end()) unknown(k, v, known_);
    }
  }
  /// Number, string or boolean with the key table's default when absent.
  double number_or_default(const std::string& key) {
    return number(key).value_or(default_number(schema_name_, key));
  }
  std::string string_or_default(const std::string& key) {
    return string(key).value_or(default_string(schema_name_, key));
  }
  bool boolean_or_default(const std::string& key) {
    return boolean(key).value_or(default_boolean(schema_name_, key));
  }

  const std::string& path() const { return path_; }

 private:
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "a table";
      case toml::node_type::array: return "an array";
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      default: return "a date/time";
    }
  }
  /// "[name]" for a table key of the top level, "'name'" otherwise.
  std::string shown(const std::string& key) const {
    if (path_.empty())
      if (const SceneKey* s = find_scene_key("", key); s && is_table_key(*s)) return key_display(*s);
    return "'" + key + "'";
  }
  [[noreturn]] void unknown(const toml::key& k, const toml::node& v,
                            const std::vector<std::string>& candidates) const {
    const std::string key(k.str());
    const std::string best = closest_word(key, candidates);
    const std::string hint = best.empty() ? "" : " (did you mean " + shown(best) + "?)";
    std::string list;
    for (const std::string& cand : candidates) list += (list.empty() ? "" : ", ") + cand;
    const std::string what = v.is_array_of_tables() ? "unknown table [[" + key + "]]"
                             : v.is_table()         ? "unknown table [" + key + "]"
                                                    : "unknown key";
    ctx_.fail_at_key(join(path_, key), k,
                     what + " in " + display_ + hint + "; known keys: " + list);
  }
  const Context& ctx_;
  const toml::table& table_;
  std::string path_, display_;
  std::string schema_name_;
  std::vector<const SceneKey*> schema_;
  std::vector<std::string> known_;
};

/// Stands in for an absent optional table, so that its defaults are read the same way.
const toml::table kNoTable;

// Plausible ground materials, far enough out that only a unit slip falls outside: the softest
// soils have vs of some 20-50 m/s; nothing in the Earth is faster than about 14 km/s (vp at the
// base of the mantle) or denser than its inner core (13 000 kg/m^3); water is 1000 kg/m^3.
constexpr double kMinSpeed = 10.0;       // m/s
constexpr double kMaxSpeed = 20000.0;    // m/s
constexpr double kMinDensity = 100.0;    // kg/m^3
constexpr double kMaxDensity = 25000.0;  // kg/m^3
// Plausibility bounds for the rest: far outside any model, and well inside double range.
constexpr double kMaxAmplitude = 1e20;  // N/m or m/s
constexpr double kMaxTime = 1e6;        // s
constexpr std::size_t kMaxReceiverName = 200;  // file names are at most 255 bytes

/// Refuses text that toml++ 3.3 (Debian 12) must not see: its whitespace test reaches
/// __builtin_unreachable() (undefined behaviour) for many non-ASCII characters (U+00A1-U+0499,
/// U+2CEE-U+30E7, U+FCF6-U+FEFE; found by fuzzing). It applies that test outside
/// strings and comments, where TOML allows only ASCII anyway, and right after a backslash in a
/// """ string, where an escape says the same. `where(line, column)` prefixes the message.
template <class Where>
void check_toml_text(const std::string& text, Where where) {
  enum class State { code, comment, basic, literal, ml_basic, ml_literal } st = State::code;
  std::size_t line = 1, line_start = 0;
  auto fail = [&](std::size_t k, const std::string& what) {
    throw InputError(where(line, k - line_start + 1) + what);
  };
  auto at = [&](std::size_t k, const char* s) { return text.compare(k, std::strlen(s), s) == 0; };
  auto newline = [&](std::size_t k) {
    ++line;
    line_start = k + 1;
  };
  // A quote opens a string only where a key or a value starts; inside a bare word
  // (5x'abc) toml++ reads on through it to the next delimiter (found by fuzzing).
  char last = '\n';  // the last character of code other than spaces and tabs
  for (std::size_t k = at(0, "\xEF\xBB\xBF") ? 3 : 0; k < text.size(); ++k) {  // after a BOM
    const char c = text[k];
    if (c == '\n') newline(k);
    const bool opens = last != '\0' && std::strchr("=[,{.\n", last) != nullptr;
    if (st == State::code && c != ' ' && c != '\t') last = c;
    switch (st) {
      case State::code:
        if ((c == '"' || c == '\'') && !opens) {
          // part of a bare word: the character after it is code again
        } else if (c == '#') {
          st = State::comment;
        } else if (at(k, "\"\"\"")) {
          st = State::ml_basic;
          k += 2;
        } else if (at(k, "'''")) {
          st = State::ml_literal;
          k += 2;
        } else if (c == '"') {
          st = State::basic;
        } else if (c == '\'') {
          st = State::literal;
        } else if (static_cast<unsigned char>(c) >= 0x80) {
          fail(k, "a non-ASCII character outside a string or comment; TOML allows only ASCII "
                  "there: put text in quotes");
        }
        break;
      case State::comment:
        if (c == '\n') {
          st = State::code;
          last = c;
        }
        break;
      case State::basic:
        if (c == '\\' && k + 1 < text.size() && text[k + 1] != '\n') ++k;
        else if (c == '"' || c == '\n') st = State::code;
        break;
      case State::literal:
        if (c == '\'' || c == '\n') st = State::code;
        break;
      case State::ml_basic:
        if (c == '\\') {
          // An escape, or a line-ending backslash that trims the whitespace after it.
          std::size_t e = k + 1;
          while (e < text.size() && (text[e] == ' ' || text[e] == '\t' || text[e] == '\r' || text[e] == '\n')) {
            if (text[e] == '\n') newline(e);
            ++e;
          }
          if (e < text.size() && static_cast<unsigned char>(text[e]) >= 0x80)
            fail(e, "a non-ASCII character right after a backslash in a \"\"\" string, which the "
                    "TOML parser of this build (toml++ 3.3) mishandles; write it as an escape "
                    "\\uXXXX");
          k = e == k + 1 ? k + 1 : e - 1;
        } else if (at(k, "\"\"\"")) {
          k += 2;
          while (k + 1 < text.size() && text[k + 1] == '"') ++k;  // """" ends with a quote
          st = State::code;
        }
        break;
      case State::ml_literal:
        if (at(k, "'''")) {
          k += 2;
          while (k + 1 < text.size() && text[k + 1] == '\'') ++k;
          st = State::code;
        }
        break;
    }
  }
}

/// Why a speed or a density cannot be a ground material's, naming the likely unit slip; "" when
/// it is plausible. `name` is "vp", "vs" or "rho"; vs = 0 (a fluid) is plausible.
std::string implausible(const std::string& name, double v) {
  const bool density = name == "rho";
  const double lo = density ? kMinDensity : kMinSpeed, hi = density ? kMaxDensity : kMaxSpeed;
  if ((v >= lo && v <= hi) || (name == "vs" && v == 0.0)) return "";
  auto fits = [&](double scaled) { return scaled >= lo && scaled <= hi; };
  if (density)
    return strprintf("%s = %s kg/m^3 lies outside [%s, %s] kg/m^3, the densities of ground "
                     "materials (water 1000, rocks 2000-3300 kg/m^3)%s",
                     name.c_str(), num(v).c_str(), num(lo).c_str(), num(hi).c_str(),
                     fits(1000.0 * v)
                         ? ("; it looks like g/cm^3: use " + num(1000.0 * v) + " kg/m^3").c_str()
                         : "; check the units (kg/m^3)");
  if (v < lo)
    return strprintf("%s = %s m/s is below %s m/s, slower than any ground (the softest soils "
                     "have vs of some 20 m/s)%s",
                     name.c_str(), num(v).c_str(), num(lo).c_str(),
                     fits(1000.0 * v)
                         ? ("; it looks like km/s: use " + num(1000.0 * v) + " m/s").c_str()
                         : "; check the units (m/s)");
  return strprintf("%s = %s m/s is above %s m/s, faster than anything in the Earth (at most "
                   "about 14 km/s)%s",
                   name.c_str(), num(v).c_str(), num(hi).c_str(),
                   fits(v / 100.0)    ? ("; it looks like cm/s: use " + num(v / 100.0) + " m/s").c_str()
                   : fits(v / 1000.0) ? ("; it looks like mm/s: use " + num(v / 1000.0) + " m/s").c_str()
                                      : "; check the units (m/s)");
}

/// Why a file named in the scene cannot be read ("/" exists but is a folder, for instance).
std::string not_a_file(const std::string& resolved) {
  return "'" + resolved + "' " +
         (std::filesystem::exists(resolved) ? "is not a regular file" : "does not exist") +
         " (relative paths are relative to the scene file's folder)";
}

bool is_index(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// Applies one --set KEY=VALUE to the parsed document.
void apply_override(toml::table& root, const std::string& text, Context& ctx) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + text + ": expected KEY=VALUE, e.g. --set particles.spacing=0.5");
  // Blanks around the key and the value are not part of them (--set "time.dt = 1e-4").
  auto trim = [](const std::string& t) {
    const std::size_t b = t.find_first_not_of(" \t"), e = t.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
  };
  const std::string key = trim(text.substr(0, eq)), value_text = trim(text.substr(eq + 1));
  if (key.empty())
    throw InputError("--set " + text + ": expected KEY=VALUE, e.g. --set particles.spacing=0.5");
  std::vector<std::string> parts;
  for (std::size_t a = 0;;) {
    const std::size_t b = key.find('.', a);
    parts.push_back(key.substr(a, b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  for (const std::string& p : parts)
    if (p.empty()) throw InputError("--set " + text + ": empty component in key '" + key + "'");
  if (is_index(parts.front()))
    throw InputError("--set " + text + ": a key cannot start with an index");

  // The value as TOML (numbers, booleans, "strings", [arrays]); a bare word (box, ricker)
  // becomes a string; anything else that is not valid TOML is an error.
  toml::table parsed;
  check_toml_text("v = " + value_text, [&](std::size_t, std::size_t) { return "--set " + text + ": "; });
  try {
    parsed = toml::parse("v = " + value_text);
  } catch (const toml::parse_error& e) {
    const bool bare_word =
        !value_text.empty() && std::isalpha(static_cast<unsigned char>(value_text[0])) &&
        std::all_of(value_text.begin(), value_text.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
        });
    if (!bare_word)
      throw InputError("--set " + text + ": '" + value_text + "' is not a valid TOML value (" +
                       std::string(e.description()) + "); quote strings, e.g. KEY='\"text\"'");
    parsed = toml::table{{"v", value_text}};
  }
  toml::node& value = *parsed.get("v");
  auto refuse_replacing_table = [&](const toml::node* old_node, const std::string& where) {
    if (old_node && (old_node->is_table() || old_node->is_array_of_tables()) &&
        !(value.is_table() || value.is_array_of_tables()))
      throw InputError("--set " + text + ": '" + where +
                       "' is a table; set one of its keys instead, e.g. " + where + ".KEY=VALUE");
  };

  toml::node* cur = &root;
  std::string path;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& p = parts[k];
    const bool last = k + 1 == parts.size();
    const std::string here = join(path, p);
    if (toml::table* t = cur->as_table()) {
      if (is_index(p))
        throw InputError("--set " + text + ": '" + path + "' is a table, not a list of tables");
      if (last) {
        refuse_replacing_table(t->get(p), here);
        t->insert_or_assign(p, std::move(value));
      } else {
        toml::node* next = t->get(p);
        if (!next) {
          if (is_index(parts[k + 1]))
            throw InputError("--set " + text + ": the scene has no [[" + p + "]] tables");
          t->insert(p, toml::table{});
          next = t->get(p);
        }
        cur = next;
      }
    } else if (toml::array* a = cur->as_array()) {
      if (!is_index(p))
        throw InputError("--set " + text + ": '" + path + "' is a list of tables; give an index "
                         "from 0 (e.g. " + path + ".0) instead of '" + p + "'");
      if (p.size() > 9)
        throw InputError(strprintf("--set %s: '%s' has only %zu entries (indices from 0)",
                                   text.c_str(), path.c_str(), a->size()));
      const std::size_t idx = std::stoul(p);
      if (idx >= a->size())
        throw InputError(strprintf("--set %s: '%s' has only %zu entries (indices from 0)",
                                   text.c_str(), path.c_str(), a->size()));
      if (last) {
        refuse_replacing_table(a->get(idx), here);
        a->replace(a->begin() + static_cast<std::ptrdiff_t>(idx), std::move(value));
      }
      else
        cur = a->get(idx);
    } else {
      throw InputError("--set " + text + ": '" + path + "' is a value, not a table");
    }
    path = here;
  }
  ctx.overridden[key] = "--set " + text;
}

/// A wavelet that the run cannot use as meant: a file whose times look like milliseconds (it
/// spans 100 times the run or more) or that never acts within the run are errors; a file
/// longer than the run, one that starts after a tenth of the run without a t0 (absolute
/// times, or times in ms of a short file), and a wavelet of which
/// a non-negligible part (more than 1e-3 of its peak) falls before t = 0 and is cut off (a
/// Ricker with t0 = 0 starts at its peak) are warnings.
void check_wavelet_timing(TableReader& r, const solver::Wavelet& w, double duration) {
  double peak = 1.0;  // the analytic wavelets are scaled to peak 1
  double first = w.t0 - 5.0 / w.f0;  // where an analytic wavelet is below 1e-10 of its peak
  if (w.samples) {
    const solver::SampledWavelet& f = *w.samples;
    peak = 0.0;
    for (double v : f.s) peak = std::max(peak, std::fabs(v));
    first = f.t.front() + w.t0;
    const double last = f.t.back() + w.t0, span = f.t.back() - f.t.front();
    const std::string key = r.has("t0") ? "t0" : "wavelet_file";
    if (span >= 100.0 * duration)
      r.fail("wavelet_file", strprintf(
          "%s spans %s s, %.0f times the run's %s s: its times look like milliseconds (or the "
          "run is far too short to see the source act); give the times in s, or lengthen "
          "time.duration",
          f.origin.c_str(), num(span).c_str(), span / duration, num(duration).c_str()));
    if (first >= duration)
      r.fail(key, strprintf("the wavelet starts at t = %s s (its first sample at %s s + t0 = %s "
                            "s), after the end of the run at %s s: the source would never act; "
                            "subtract the first time from the file's times, or lower t0",
                            num(first).c_str(), num(f.t.front()).c_str(), num(w.t0).c_str(),
                            num(duration).c_str()));
    if (last <= 0.0)
      r.fail(key, strprintf("the wavelet ends at t = %s s, before the run starts: the source "
                            "would never act; shift it with t0 = %s s",
                            num(last).c_str(), num(-f.t.front()).c_str()));
    if (span > duration)
      r.warn("wavelet_file", strprintf(
          "%s lasts %s s, longer than the run (%s s): the source still acts when the run "
          "ends; lengthen time.duration (or check that its times are in s)",
          f.origin.c_str(), num(span).c_str(), num(duration).c_str()));
    if (first > 0.1 * duration && w.t0 == 0.0)
      r.warn("wavelet_file", strprintf(
          "%s starts at t = %s s (%.0f %% of the run): the source is silent until then; if its "
          "times are absolute, subtract the first one (or give the delay as t0)",
          f.origin.c_str(), num(first).c_str(), 100.0 * first / duration));
  }
  // The part before t = 0 is cut off: its largest value (a file's samples there and its value
  // at 0; an analytic wavelet sampled at 1/800 of a period over its span).
  if (first < 0.0 && peak > 0.0) {
    double cut = std::fabs(w.value(0.0));
    if (w.samples) {
      for (std::size_t k = 0; k < w.samples->t.size() && w.samples->t[k] + w.t0 < 0.0; ++k)
        cut = std::max(cut, std::fabs(w.samples->s[k]));
    } else {
      const int n = 4000;
      for (int k = 0; k < n; ++k) cut = std::max(cut, std::fabs(w.value(first * (1.0 - double(k) / n))));
    }
    if (cut > 1e-3 * peak) {
      if (w.samples)
        r.warn(r.has("t0") ? "t0" : "wavelet_file", strprintf(
            "the wavelet reaches %.3g of its peak before t = 0, where it is cut off: the run "
            "starts it abruptly; shift it with t0 = %s s so that it starts at its first sample",
            cut / peak, num(-w.samples->t.front()).c_str()));
      else
        r.warn("t0", strprintf(
            "the \"%s\" wavelet reaches %.3g of its peak before t = 0 (t0 = %s s), where it is cut "
            "off: the run starts it abruptly (a jump in force the seismograms and the energy "
            "balance show); use t0 >= %s s (1.2 / f0, the default) so that it starts at rest",
            solver::wavelet_name(w.type), cut, num(w.t0).c_str(), num(1.2 / w.f0).c_str()));
    }
  }
}

/// One time function for every source (shape, f0, t0, samples; amplitude and direction free).
bool same_time_function(const solver::Wavelet& a, const solver::Wavelet& b) {
  if (a.type != b.type || a.t0 != b.t0) return false;
  if (a.type != solver::WaveletType::sampled) return a.f0 == b.f0;
  return a.samples == b.samples || (a.samples->t == b.samples->t && a.samples->s == b.samples->s);
}

/// output.remove_time_dispersion = true: the correction (postproc/time_dispersion) is exact
/// when every motion comes from sources that share one time function, and its files must not
/// take a receiver's name.
void check_time_dispersion_removal(TableReader& r, const Scene& scene) {
  const std::string key = "remove_time_dispersion";
  if (scene.initial_wave)
    r.fail(key, "the run starts from an [initial_wave]; the time-dispersion correction needs "
                "every motion to come from [[source]] time functions (docs/method.md); remove "
                "[initial_wave] or set output.remove_time_dispersion = false");
  for (std::size_t k = 1; k < scene.sources.size(); ++k)
    if (!same_time_function(scene.sources[0].wavelet, scene.sources[k].wavelet))
      r.fail(key, strprintf(
          "source %zu has the time function %s, source 0 %s: the time-dispersion correction is "
          "exact only when every source shares one time function (the same wavelet, f0 and t0; "
          "amplitudes, directions and kinds may differ); give every source the same wavelet, "
          "run them separately, or set output.remove_time_dispersion = false",
          k, scene.sources[k].wavelet.describe().c_str(),
          scene.sources[0].wavelet.describe().c_str()));
  for (const solver::Receiver& rec : scene.receivers)
    if (rec.name.size() >= 4 && rec.name.compare(rec.name.size() - 4, 4, ".tdc") == 0)
      r.fail(key, "receiver '" + rec.name + "' ends in .tdc, like the corrected seismograms "
                  "(NAME.tdc.csv); rename the receiver");
}

solver::WeightFunction parse_weight(TableReader& r) {
  const std::string w = r.string_or_default("weight");
  if (w == "mps") return solver::WeightFunction::mps;
  if (w == "uniform") return solver::WeightFunction::uniform;
  if (w == "quadratic") return solver::WeightFunction::quadratic;
  r.fail("weight", "unknown weight '" + w + "'; use \"mps\" (re/r - 1, default), \"uniform\" "
                   "or \"quadratic\"");
}

}  // namespace

std::string Scene::where(const std::string& key) const {
  const auto it = origins.find(key);
  return it != origins.end() ? it->second.text : path;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides,
                 const std::string& read_from) {
  Scene scene;
  scene.path = path;
  const std::string& file = read_from.empty() ? path : read_from;
  if (!std::filesystem::is_regular_file(file))
    throw InputError("scene file '" + file + "' does not exist or is not a file");
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError("cannot read the scene file '" + file + "'");
  check_toml_text(text, [&](std::size_t line, std::size_t col) {
    return strprintf("%s:%zu:%zu: ", file.c_str(), line, col);
  });
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(strprintf("%s:%u:%u: TOML syntax error: %s", file.c_str(),
                               e.source().begin.line, e.source().begin.column,
                               std::string(e.description()).c_str()));
  }
  Context ctx;
  ctx.file = file;
  ctx.origins = &scene.origins;
  ctx.warnings = &scene.warnings;
  for (const std::string& o : overrides) apply_override(root, o, ctx);

  TableReader top(ctx, root, "", "the scene", "");
  scene.title = top.string("title").value_or(std::filesystem::path(path).stem().string());

  // [domain]
  const toml::table* domain = top.table("domain");
  if (!domain) top.missing("domain", "the [domain] table");
  {
    TableReader r(ctx, *domain, "domain", "[domain]", "domain");
    const auto type = r.string("type");
    if (!type) r.missing("type", "\"box\", \"profile\" or \"gmsh\"");
    scene.domain_type = *type;
    const std::filesystem::path scene_dir = std::filesystem::path(path).parent_path();
    auto resolve = [&](const std::string& f) {
      const std::filesystem::path fp(f);
      return (fp.is_absolute() ? fp : scene_dir / fp).lexically_normal().string();
    };
    auto file_key = [&](TableReader& t, const char* what) {
      const auto f = t.string("file");
      if (!f) t.missing("file", what);
      const std::string resolved = resolve(*f);
      if (!std::filesystem::is_regular_file(resolved))
        t.fail("file", not_a_file(resolved));
      return resolved;
    };
    auto profile_format = [&](TableReader& t) {
      geometry::ProfileFormat f;
      if (const toml::node* c = t.node("columns")) {
        const toml::array* a = c->as_array();
        if (!a || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer())
          t.fail("columns", "expected two column numbers [distance, elevation] counted from 1, "
                            "e.g. [3, 4] for gmt project | gmt grdtrack output");
        f.distance_column = static_cast<int>((*a)[0].as_integer()->get());
        f.elevation_column = static_cast<int>((*a)[1].as_integer()->get());
        if (f.distance_column < 1 || f.elevation_column < 1 || f.distance_column > 1000 ||
            f.elevation_column > 1000 || f.distance_column == f.elevation_column)
          t.fail("columns", "two different column numbers counted from 1");
      }
      const std::string unit = t.string_or_default("distance_unit");
      if (unit == "km")
        f.distance_scale = 1000.0;
      else if (unit != "m")
        t.fail("distance_unit", "'" + unit + "': use \"m\" or \"km\"");
      return f;
    };
    if (*type == "box") {
      scene.box.xmin = r.required_number("xmin", "m");
      scene.box.xmax = r.required_number("xmax", "m");
      scene.box.ymin = r.required_number("ymin", "m");
      scene.box.ymax = r.required_number("ymax", "m");
      r.finish();
      if (!(scene.box.xmin < scene.box.xmax))
        r.fail("xmax", strprintf("xmax = %s m must be larger than xmin = %s m",
                                 num(scene.box.xmax).c_str(), num(scene.box.xmin).c_str()));
      if (!(scene.box.ymin < scene.box.ymax))
        r.fail("ymax", strprintf("ymax = %s m must be larger than ymin = %s m",
                                 num(scene.box.ymax).c_str(), num(scene.box.ymin).c_str()));
    } else if (*type == "profile") {
      scene.profile.file = file_key(r, "the topography profile file (distance, elevation)");
      scene.profile.format = profile_format(r);
      scene.profile.bottom = r.required_number("bottom", "elevation of the flat bottom in m");
      scene.profile.resample = r.number("resample");
      if (scene.profile.resample && !(*scene.profile.resample > 0.0))
        r.fail("resample", "must be a positive step in m");
      const std::string interp = r.string_or_default("interpolation");
      if (interp == "spline")
        scene.profile.interpolation = geometry::Interpolation::spline;
      else if (interp != "linear")
        r.fail("interpolation", "'" + interp + "': use \"linear\" or \"spline\"");
      r.finish();
    } else if (*type == "gmsh") {
      scene.gmsh_file = file_key(r, "a 2D gmsh model, .geo or .msh");
      r.finish();
    } else {
      r.fail("type", "unknown domain type \"" + *type + "\"; use \"box\", \"profile\" or \"gmsh\"");
    }

    // [[interface]] layers (profile files with the material below them)
    const auto layer_tables = top.tables("interface");
    for (std::size_t k = 0; k < layer_tables.size(); ++k) {
      const std::string lp = strprintf("interface.%zu", k);
      TableReader lr(ctx, *layer_tables[k], lp, "[[interface]] " + std::to_string(k), "interface");
      geometry::InterfaceSpec spec;
      spec.file = file_key(lr, "the interface profile file (distance, elevation)");
      spec.format = profile_format(lr);
      const auto mat = lr.string("material");
      if (!mat) lr.missing("material", "the name of the material below the interface");
      spec.material = *mat;
      lr.finish();
      if (*type == "gmsh")
        lr.fail("file", "gmsh models define their layers as physical surfaces; remove "
                        "[[interface]] or use a profile domain");
      scene.interfaces.push_back(spec);
    }
  }

  // [[material]]
  std::vector<std::optional<double>> material_e_hat;  // [[material]] artificial_force
  std::string material_e_hat_at;                      // where the first one is given
  const auto materials = top.tables("material");
  if (materials.empty()) top.missing("material", "at least one [[material]] table");
  for (std::size_t k = 0; k < materials.size(); ++k) {
    const std::string p = strprintf("material.%zu", k);
    TableReader r(ctx, *materials[k], p, "[[material]] " + std::to_string(k), "material");
    solver::Material m;
    m.name = r.string("name").value_or(strprintf("material%zu", k));
    if (const auto grid_file = r.string("grid")) {
      // A gridded material: vp, vs, rho from the model file; the fields hold its bounds.
      for (const char* key : {"vp", "vs", "rho"})
        if (r.has(key))
          r.fail(key, std::string(key) + " is given with grid: a gridded material takes vp, vs "
                      "and rho from its file; remove one of them");
      const std::filesystem::path fp(*grid_file);
      const std::string resolved =
          (fp.is_absolute() ? fp : std::filesystem::path(path).parent_path() / fp).lexically_normal().string();
      if (!std::filesystem::is_regular_file(resolved))
        r.fail("grid", not_a_file(resolved));
      try {
        auto grid = std::make_shared<solver::MaterialGrid>(solver::read_material_grid(resolved));
        m.vp = grid->vp_max;
        m.vs = grid->vs_min;
        m.rho = grid->rho_max;
        m.grid = std::move(grid);
      } catch (const InputError& e) {
        r.fail("grid", e.what());
      }
    } else {
      m.vp = r.required_number("vp", "P-wave speed in m/s (or grid = a gridded model file)");
      m.vs = r.required_number("vs", "S-wave speed in m/s");
      m.rho = r.required_number("rho", "density in kg/m^3");
    }
    const std::optional<double> e_hat = r.number("artificial_force");
    if (e_hat && !(*e_hat >= 0.0 && *e_hat <= 10.0))
      r.fail("artificial_force", "E_hat / E of this material must lie in [0, 10]; the paper's best "
                                 "is 0.5");
    material_e_hat.push_back(e_hat);
    if (e_hat && material_e_hat_at.empty()) material_e_hat_at = r.located("artificial_force");
    r.finish();
    if (m.grid) {
      // Node by node, so that the message names the place (the reader checked each row).
      const solver::MaterialGrid& g = *m.grid;
      for (std::size_t n = 0; n < g.vp.size(); ++n)
        for (const auto& [name, value] : {std::pair<std::string, double>{"vp", g.vp[n]},
                                          {"vs", g.vs[n]}, {"rho", g.rho[n]}}) {
          const std::string why = implausible(name, value);
          if (!why.empty())
            r.fail("grid", strprintf("%s: the node at (%s, %s) m has %s; fix the file's units "
                                     "(columns x y vp vs rho in m, m, m/s, m/s, kg/m^3)",
                                     g.file.c_str(),
                                     num(g.x0 + static_cast<double>(n % static_cast<std::size_t>(g.nx)) * g.dx).c_str(),
                                     num(g.y0 + static_cast<double>(n / static_cast<std::size_t>(g.nx)) * g.dy).c_str(),
                                     why.c_str()));
        }
    }
    // Key by key, so that the message points at the offending value (a grid's rows are
    // checked by its reader).
    if (!m.grid) {
      if (!(m.vp > 0.0)) r.fail("vp", "vp = " + num(m.vp) + " m/s; the P-wave speed must be > 0");
      if (const std::string why = implausible("vp", m.vp); !why.empty()) r.fail("vp", why);
      if (!(m.rho > 0.0)) r.fail("rho", "rho = " + num(m.rho) + " kg/m^3; the density must be > 0");
      if (const std::string why = implausible("rho", m.rho); !why.empty()) r.fail("rho", why);
      if (m.vs < 0.0) r.fail("vs", "vs = " + num(m.vs) + " m/s; the S-wave speed must be >= 0");
      if (const std::string why = implausible("vs", m.vs); !why.empty() && m.vs < m.vp)
        r.fail("vs", why);
      if (m.vs >= m.vp)
        r.fail("vs", "vs = " + num(m.vs) + " m/s is not below vp = " + num(m.vp) +
                         " m/s; an elastic solid needs vs < vp (check that the two are not swapped)");
      solver::validate_material(m, ctx.where(p, materials[k]) + ": " + p + " '" + m.name + "'");
    }
    for (const solver::Material& other : scene.materials)
      if (other.name == m.name)
        ctx.fail(p + ".name", materials[k], "material name '" + m.name + "' is used twice");
    scene.materials.push_back(m);
  }
  for (const auto& l : scene.interfaces) {
    bool known = false;
    for (const auto& m : scene.materials) known |= m.name == l.material;
    if (!known) {
      std::string names;
      for (const auto& m : scene.materials) names += (names.empty() ? "" : ", ") + m.name;
      throw InputError(l.file + ": [[interface]] material '" + l.material +
                       "' is not one of the scene's materials (" + names + ")");
    }
  }
  if (scene.domain_type != "gmsh")
    for (std::size_t k = 1; k < scene.materials.size(); ++k) {
      bool used = false;
      for (const auto& l : scene.interfaces) used |= l.material == scene.materials[k].name;
      if (!used)
        ctx.fail(strprintf("material.%zu", k), materials[k],
                 "material '" + scene.materials[k].name + "' is used by no [[interface]]; the "
                 "first material fills the domain and further ones need an interface (or a gmsh "
                 "physical surface) to claim ground");
    }

  // [particles]
  const toml::table* particles = top.table("particles");
  if (!particles) top.missing("particles", "the [particles] table with the spacing");
  {
    TableReader r(ctx, *particles, "particles", "[particles]", "particles");
    scene.spacing = r.required_number("spacing", "particle spacing h in m");
    if (!(scene.spacing > 0.0)) r.fail("spacing", "must be > 0 m");
    scene.hpm.influence_radius = r.number_or_default("influence_radius");
    const std::string surface = r.string_or_default("surface");
    if (surface == "conforming")
      scene.surface = particles::SurfaceMode::conforming;
    else if (surface == "fitted")
      scene.surface = particles::SurfaceMode::fitted;
    else if (surface != "staircase")
      r.fail("surface", "'" + surface + "': use \"fitted\" (lattice columns bent to follow the "
                        "surface, the default), \"staircase\" (lattice cells, the paper's) or "
                        "\"conforming\" (particles on the free surface)");
    if (!(scene.hpm.influence_radius > 1.0 && scene.hpm.influence_radius <= 4.0))
      r.fail("influence_radius", num(scene.hpm.influence_radius) +
                                     " (in units of the spacing) must lie in (1, 4]; the paper "
                                     "uses 1.9 (the 8 nearest neighbours)");
    r.finish();
  }

  // [hpm]
  {  // read also when absent, so that its defaults come from the key table
    const toml::table* given = top.table("hpm");
    TableReader r(ctx, given ? *given : kNoTable, "hpm", "[hpm]", "hpm");
    scene.hpm.artificial_force_ratio = r.number_or_default("artificial_force");
    if (!(scene.hpm.artificial_force_ratio >= 0.0 && scene.hpm.artificial_force_ratio <= 10.0))
      r.fail("artificial_force", "must lie in [0, 10] (E_hat/E; 0.5 is the paper's best value, "
                                 "0 switches the artificial force off)");
    scene.hpm.artificial_force_factor = r.number_or_default("artificial_force_factor");
    if (!(scene.hpm.artificial_force_factor > 0.0 && scene.hpm.artificial_force_factor <= 10.0))
      r.fail("artificial_force_factor", "must lie in (0, 10] (default 2, the spatial dimension d)");
    scene.hpm.nonlinear = r.boolean_or_default("nonlinear");  // linear elastic media
    // Bitwise identical either way; false is for comparisons and benchmarks.
    scene.hpm.active_region = r.boolean_or_default("active_region");
    if (const auto margin = r.number("active_region_margin")) {
      if (!(*margin >= 2.0 && *margin <= 1e6))
        r.fail("active_region_margin", "must be >= 2 spacings (the distance rule skips "
                                       "particles beyond vp_max t + margin h from every source)");
      if (!scene.hpm.active_region)
        r.fail("active_region_margin", "needs active_region = true");
      scene.hpm.active_region_margin = *margin;
    }
    scene.hpm.weight = parse_weight(r);
    {
      const std::string st = r.string_or_default("stabiliser");
      scene.hpm_stabiliser_given = st;
      // The largest lambda / mu of the materials (gridded: over its nodes; a fluid: infinite).
      double lam_mu = 0.0;
      std::string stiffest;
      for (const solver::Material& m : scene.materials) {
        double ratio = m.vs > 0.0 ? m.vp / m.vs : INFINITY;
        if (m.grid)
          for (std::size_t k = 0; k < m.grid->vp.size(); ++k)
            ratio = std::max(ratio, m.grid->vs[k] > 0.0 ? m.grid->vp[k] / m.grid->vs[k] : INFINITY);
        if (ratio * ratio - 2.0 > lam_mu || stiffest.empty()) {
          lam_mu = std::max(lam_mu, ratio * ratio - 2.0);
          stiffest = strprintf("'%s' (vp/vs %s)", m.name.c_str(), num(ratio).c_str());
        }
      }
      // The dispersion-free stabiliser's transverse pair stiffness turns negative above
      // lambda / mu = 1.62 (vp/vs 1.90, Poisson's ratio 0.31): its energy is then no longer
      // positive for every motion, and at material interfaces the operator can lose
      // positivity (docs/stability.md: a 1:10 contrast at Poisson 0.45 has no stable dt).
      const double r_e = scene.hpm.influence_radius;
      bool df_positive = r_e > std::sqrt(2.0) && r_e < 2.0 && std::isfinite(lam_mu);
      if (df_positive) {
        const solver::PairStiffness k =
            solver::dispersion_free_coefficients(scene.hpm.weight, r_e, lam_mu);
        df_positive = k.axis_l >= 0.0 && k.axis_t >= 0.0 && k.diag_l >= 0.0 && k.diag_t >= 0.0;
      }
      const bool e_hat_given = (given && given->contains("artificial_force")) || !material_e_hat_at.empty();
      if (st == "kondo")
        scene.hpm.stabiliser = solver::Stabiliser::kondo;
      else if (st == "dispersion_free")
        scene.hpm.stabiliser = solver::Stabiliser::dispersion_free;
      else if (st == "auto") {
        if (e_hat_given) {
          scene.hpm.stabiliser = solver::Stabiliser::kondo;
          scene.hpm_stabiliser_reason = "auto: an artificial_force is given";
        } else if (!(r_e > std::sqrt(2.0) && r_e < 2.0)) {
          scene.hpm.stabiliser = solver::Stabiliser::kondo;
          scene.hpm_stabiliser_reason = strprintf(
              "auto: the dispersion-free stabiliser needs influence_radius between sqrt(2) and "
              "2 (now %s)", num(r_e).c_str());
        } else if (!df_positive) {
          scene.hpm.stabiliser = solver::Stabiliser::kondo;
          scene.hpm_stabiliser_reason = "auto: material " + stiffest +
              " has vp/vs above 1.90, where the dispersion-free stabiliser's transverse pair "
              "stiffness is negative and positivity at interfaces is not guaranteed";
        } else {
          scene.hpm.stabiliser = solver::Stabiliser::dispersion_free;
          scene.hpm_stabiliser_reason = "auto: every material has vp/vs <= 1.90";
        }
      } else
        r.fail("stabiliser", "unknown stabiliser '" + st + "'; use \"auto\" (the default: "
                             "dispersion-free where every material has vp/vs <= 1.90 and no "
                             "artificial_force is given, else Kondo's), \"dispersion_free\" "
                             "(docs/method.md) or \"kondo\" (the paper's artificial force, "
                             "E_hat = hpm.artificial_force)");
      if (st == "dispersion_free" && !df_positive && std::isfinite(lam_mu) && r_e > std::sqrt(2.0) &&
          r_e < 2.0)
        r.warn("stabiliser", "\"dispersion_free\" with material " + stiffest +
                             ": above vp/vs 1.90 its transverse pair stiffness is negative, and "
                             "at material interfaces the operator can lose positivity (no dt is "
                             "then stable; docs/stability.md); use \"auto\" or \"kondo\"");
      if (scene.hpm.stabiliser == solver::Stabiliser::dispersion_free &&
          !material_e_hat_at.empty())
        throw InputError(material_e_hat_at + ": applies to hpm.stabiliser = \"kondo\" only (the "
                         "paper's artificial force); add stabiliser = \"kondo\" to [hpm], or "
                         "remove artificial_force for the default dispersion-free stabiliser, "
                         "which has no E_hat");
      if (scene.hpm.stabiliser == solver::Stabiliser::dispersion_free && given &&
          given->contains("artificial_force"))
        r.fail("artificial_force", "applies to hpm.stabiliser = \"kondo\" only (the paper's "
                                   "artificial force); add stabiliser = \"kondo\" to [hpm], "
                                   "or remove artificial_force for the default "
                                   "dispersion-free stabiliser, which has no E_hat");
    }
    scene.hpm_free_surface = r.string_or_default("free_surface");
    if (scene.hpm_free_surface != "auto" && scene.hpm_free_surface != "consistent" &&
        scene.hpm_free_surface != "natural")
      r.fail("free_surface", "'" + scene.hpm_free_surface + "': use \"auto\" (the default: "
                             "consistent where it applies), \"consistent\" or \"natural\" "
                             "(docs/method.md)");
    if (const auto absorber = r.string("absorber")) {
      if (*absorber != "sponge" && *absorber != "cpml")
        r.fail("absorber", "'" + *absorber + "': use \"sponge\" (default) or \"cpml\" "
                           "(experimental convolutional PML; box and profile domains, small strain)");
      scene.hpm_cpml = *absorber == "cpml";
    }
    // The consistent free surface (solver/hpm/surface_closure.hpp) where it applies.
    std::string why_not;
    if (scene.hpm.stabiliser != solver::Stabiliser::dispersion_free)
      why_not = "it needs hpm.stabiliser = \"dispersion_free\"";
    else if (scene.surface == particles::SurfaceMode::conforming)
      why_not = "it needs lattice columns (particles.surface = \"staircase\" or \"fitted\")";
    else if (scene.hpm.nonlinear)
      why_not = "it is small strain only (hpm.nonlinear = false)";
    else if (scene.hpm_cpml)
      why_not = "it does not combine with hpm.absorber = \"cpml\" (experimental)";
    if (scene.hpm_free_surface == "consistent" && !why_not.empty())
      r.fail("free_surface", "\"consistent\": " + why_not + "; or use \"natural\"");
    scene.hpm.consistent_surface = scene.hpm_free_surface != "natural" && why_not.empty();
    r.finish();
  }

  // Per-material E_hat ([[material]] artificial_force; the [hpm] value where not given).
  bool any_material_e_hat = false;
  for (const auto& e : material_e_hat) any_material_e_hat = any_material_e_hat || e.has_value();
  if (any_material_e_hat)
    for (const auto& e : material_e_hat)
      scene.hpm.artificial_force_per_material.push_back(e.value_or(scene.hpm.artificial_force_ratio));

  // [fdm] and [fem]: the reference solvers (used with --method fdm / fem).
  scene.fdm_spacing = scene.spacing;
  {  // read also when absent, so that its defaults come from the key table
    const toml::table* given = top.table("fdm");
    TableReader r(ctx, given ? *given : kNoTable, "fdm", "[fdm]", "fdm");
    const double order = r.number_or_default("order");
    if (order != 2.0 && order != 4.0)
      r.fail("order", num(order) + ": use 2 or 4 (the spatial order of the staggered-grid "
                                   "operators; default 4)");
    scene.fdm_order = static_cast<int>(order);
    scene.fdm_spacing = r.number("spacing").value_or(scene.spacing);
    if (!(scene.fdm_spacing > 0.0)) r.fail("spacing", "must be > 0 m (default: particles.spacing)");
    if (const auto absorber = r.string("absorber")) {
      if (*absorber != "sponge" && *absorber != "cpml")
        r.fail("absorber", "'" + *absorber + "': use \"sponge\" (the graded damping all three "
                           "methods share, default) or \"cpml\" (a convolutional PML)");
      scene.fdm_cpml = *absorber == "cpml";
    }
    r.finish();
  }
  scene.fem_element_size = scene.spacing;
  if (const toml::table* fem = top.table("fem")) {
    TableReader r(ctx, *fem, "fem", "[fem]", "fem");
    scene.fem_element_size = r.number("element_size").value_or(scene.spacing);
    if (!(scene.fem_element_size > 0.0))
      r.fail("element_size", "must be > 0 m (default: particles.spacing)");
    r.finish();
  }

  // [time]
  const toml::table* time = top.table("time");
  if (!time) top.missing("time", "the [time] table with the duration");
  {
    TableReader r(ctx, *time, "time", "[time]", "time");
    scene.time.duration = r.required_number("duration", "simulated time in s");
    if (!(scene.time.duration > 0.0)) r.fail("duration", "must be > 0 s");
    scene.time.dt = r.number("dt");
    const std::string scheme = r.string_or_default("scheme");
    scene.time_scheme_auto = scheme == "auto";
    if (scheme == "fourth_order" || scheme == "auto")
      scene.time.scheme = solver::TimeScheme::fourth_order;  // "auto": revisited after [output]
    else if (scheme == "verlet")
      scene.time.scheme = solver::TimeScheme::verlet;
    else
      r.fail("scheme", "'" + scheme + "': use \"auto\" (the default: fourth_order for HPM "
                       "where it applies), \"fourth_order\" (HPM only: the modified-equation "
                       "step, two force evaluations, stable to sqrt(3) x Verlet's dt) or "
                       "\"verlet\" (Stormer-Verlet, second order, the paper's)");
    if (!scene.time_scheme_auto && scene.time.scheme == solver::TimeScheme::fourth_order &&
        scene.hpm_cpml)
      r.fail("scheme", "\"fourth_order\" does not work with hpm.absorber = \"cpml\" yet (the "
                       "C-PML's memory variables are integrated for Verlet): use the sponge, or "
                       "set time.scheme = \"verlet\" (or \"auto\")");
    if (scene.time.dt && !(*scene.time.dt > 0.0)) r.fail("dt", "must be > 0 s");
    scene.time.allow_unstable = r.boolean_or_default("allow_unstable");
    if (scene.time.allow_unstable && !scene.time.dt)
      r.fail("allow_unstable", "only makes sense with an explicit time.dt");
    const auto safety = r.number("safety");
    if (safety && scene.time.dt)
      r.fail("safety", "has no effect when time.dt is given; remove one of the two");
    scene.time.safety = safety.value_or(default_number("time", "safety"));
    if (!(scene.time.safety > 0.0 && scene.time.safety <= 0.99))
      r.fail("safety", "must lie in (0, 0.99]: the default dt is safety x the stability limit, "
                       "and runs at the limit itself blow up (docs/stability.md)");
    r.finish();
  }

  // [initial_wave]
  if (const toml::table* iw = top.table("initial_wave")) {
    TableReader r(ctx, *iw, "initial_wave", "[initial_wave]", "initial_wave");
    postproc::InitialWave w;
    const std::string type = r.string("type").value_or("");
    if (type == "rayleigh")
      w.type = postproc::InitialWaveType::rayleigh;
    else if (type == "plane_p")
      w.type = postproc::InitialWaveType::plane_p;
    else if (type == "plane_s")
      w.type = postproc::InitialWaveType::plane_s;
    else
      r.fail("type", "'" + type + "': use \"rayleigh\" (a Rayleigh-wave packet on a flat "
                     "surface), \"plane_p\" or \"plane_s\" (a plane pulse travelling up)");
    w.f0 = r.required_number("f0", "centre frequency in Hz");
    if (!(w.f0 > 0.0)) r.fail("f0", "must be > 0 Hz");
    w.amplitude = r.number_or_default("amplitude");
    if (!(std::fabs(w.amplitude) > 0.0 && std::fabs(w.amplitude) <= 1e3))
      r.fail("amplitude", "peak displacement in m: nonzero, at most 1e3 m in magnitude");
    if (w.type == postproc::InitialWaveType::rayleigh) {
      w.position = r.required_number("x0", "centre of the packet along x in m");
      w.direction = r.number_or_default("direction");
      if (w.direction != 1.0 && w.direction != -1.0)
        r.fail("direction", "1 (towards +x) or -1 (towards -x)");
      w.cycles = r.number_or_default("cycles");
      if (!(w.cycles >= 0.5 && w.cycles <= 50.0))
        r.fail("cycles", "the envelope half-width in wavelengths must lie in [0.5, 50]");
    } else {
      w.position = r.required_number("y0", "height of the pulse's centre at t = 0 in m");
    }
    r.finish();
    scene.initial_wave = w;
  }

  // [[source]]
  const auto sources = top.tables("source");
  if (sources.empty() && !scene.initial_wave)
    top.missing("source", "at least one [[source]] table (or an [initial_wave])");
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const std::string p = strprintf("source.%zu", k);
    TableReader r(ctx, *sources[k], p, "[[source]] " + std::to_string(k), "source");
    solver::PointSource s;
    const auto pos = r.vec2("position");
    if (!pos) r.missing("position", "[x, y] in m");
    s.position = *pos;
    scene.source_on_surface.push_back(r.boolean_or_default("on_surface") ? 1 : 0);
    const std::string type = r.string_or_default("type");
    if (type == "force" || type == "velocity") {
      s.type = type == "force" ? solver::SourceType::force : solver::SourceType::velocity;
      if (r.has("moment"))
        r.fail("moment", "source type \"" + type + "\" has a direction and an amplitude, not a moment; "
                         "for a moment tensor set type = \"moment\", \"explosion\" or "
                         "\"double_couple\"");
      const auto dir = r.vec2("direction");
      if (!dir) r.missing("direction", "unit vector [dx, dy] of the force");
      const double len = norm(*dir);
      if (std::fabs(len - 1.0) > 1e-6)
        r.fail("direction", strprintf("must be a unit vector, but its length is %.6g; e.g. use "
                                      "[%.6g, %.6g]",
                                      len, len > 0 ? dir->x / len : 1.0, len > 0 ? dir->y / len : 0.0));
      s.direction = *dir;
      s.amplitude = r.number_or_default("amplitude");
      if (!(std::fabs(s.amplitude) <= kMaxAmplitude))
        r.fail("amplitude", "|amplitude| must be at most " + num(kMaxAmplitude) +
                                " (N/m for a force, m/s for a velocity source)");
    } else if (type == "moment" || type == "explosion" || type == "double_couple") {
      // Moment tensors (N m per metre of thickness = N): the size is the moment itself.
      s.type = solver::SourceType::moment;
      for (const char* key : {"direction", "amplitude"})
        if (r.has(key))
          r.fail(key, "source type \"" + type + "\" has no " + key + ": its size and "
                      "orientation are the moment" +
                      (type == "double_couple" ? std::string(" and fault_angle") : std::string()));
      if (type == "moment") {
        const auto m = r.numbers("moment", 3, "[Mxx, Myy, Mxy] in N m/m");
        if (!m) r.missing("moment", "the moment tensor [Mxx, Myy, Mxy] in N m/m");
        s.moment = {(*m)[0], (*m)[1], (*m)[2]};
      } else {
        const double m0 = r.required_number("moment", type == "explosion"
                                                          ? "the isotropic moment M0 in N m/m (Mxx = Myy = M0)"
                                                          : "the scalar moment M0 in N m/m");
        if (type == "explosion") {
          s.moment = {m0, m0, 0.0};
        } else {
          // Fault plane at angle phi from +x (counter-clockwise), slip s = (cos phi, sin phi)
          // of the side its normal n = (-sin phi, cos phi) points to: M = M0 (s n^T + n s^T).
          const double phi = r.required_number("fault_angle", "angle of the fault plane from +x in degrees (counter-clockwise)");
          if (!(std::fabs(phi) <= 360.0)) r.fail("fault_angle", "must lie in [-360, 360] degrees");
          const double a = 2.0 * phi * M_PI / 180.0;
          s.moment = {-m0 * std::sin(a), m0 * std::sin(a), m0 * std::cos(a)};
        }
      }
      const double biggest = std::max({std::fabs(s.moment.xx), std::fabs(s.moment.yy), std::fabs(s.moment.xy)});
      if (!(biggest <= kMaxAmplitude))
        r.fail("moment", "the moment's components must be at most " + num(kMaxAmplitude) + " N m/m");
      if (biggest == 0.0) r.fail("moment", "the moment tensor is zero: the source would do nothing");
      s.amplitude = 1.0;
    } else {
      r.fail("type", "unknown source type \"" + type + "\"; use \"force\", \"velocity\", "
                     "\"moment\", \"explosion\" or \"double_couple\"");
    }
    // Wavelets (solver/common/wavelet.hpp): t0 is the peak of the Ricker and the Gaussian, the
    // centre (zero crossing) of the Gaussian's derivative, a shift of a file; the analytic
    // ones start at rest with the default t0 = 1.2 / f0.
    const std::string wavelet = r.string_or_default("wavelet");
    if (wavelet == "file") {
      s.wavelet.type = solver::WaveletType::sampled;
      if (r.has("f0"))
        r.fail("f0", "a wavelet file has no f0: its samples set the frequency content");
      const auto f = r.string("wavelet_file");
      if (!f) r.missing("wavelet_file", "the two-column file (time in s, value) of wavelet = \"file\"");
      const std::filesystem::path fp(*f);
      const std::string resolved =
          (fp.is_absolute() ? fp : std::filesystem::path(path).parent_path() / fp).lexically_normal().string();
      if (!std::filesystem::is_regular_file(resolved))
        r.fail("wavelet_file", not_a_file(resolved));
      try {
        s.wavelet.samples = solver::read_wavelet_file(resolved);
      } catch (const InputError& e) {
        r.fail("wavelet_file", e.what());
      }
      s.wavelet.f0 = s.wavelet.samples->max_frequency / 2.5;  // for rules written in f0
      s.wavelet.t0 = r.number("t0").value_or(0.0);
    } else {
      if (wavelet == "ricker")
        s.wavelet.type = solver::WaveletType::ricker;
      else if (wavelet == "gaussian")
        s.wavelet.type = solver::WaveletType::gaussian;
      else if (wavelet == "gaussian_derivative")
        s.wavelet.type = solver::WaveletType::gaussian_derivative;
      else
        r.fail("wavelet", "unknown wavelet \"" + wavelet + "\"; use \"ricker\", \"gaussian\", "
                          "\"gaussian_derivative\" or \"file\" (with wavelet_file)");
      if (r.has("wavelet_file"))
        r.fail("wavelet_file", "only wavelet = \"file\" reads a file; this source's wavelet is \"" +
                                   wavelet + "\"");
      s.wavelet.f0 = r.required_number("f0", "centre frequency of the wavelet in Hz");
      if (!(s.wavelet.f0 > 0.0)) r.fail("f0", "must be > 0 Hz");
      s.wavelet.t0 = r.number("t0").value_or(1.2 / s.wavelet.f0);
    }
    if (s.wavelet.t0 < 0.0) r.fail("t0", "must be >= 0 s");
    if (s.wavelet.t0 > kMaxTime)
      r.fail("t0", strprintf("t0 = %s s is beyond %s s; give the time of the wavelet's peak in s",
                             num(s.wavelet.t0).c_str(), num(kMaxTime).c_str()));
    check_wavelet_timing(r, s.wavelet, scene.time.duration);
    r.finish();
    scene.sources.push_back(s);
  }

  // [[receiver]]
  const auto receivers = top.tables("receiver");
  // A character loop, not std::regex: libstdc++'s matcher recurses once per character and
  // overflows the stack on names of some 100 000 characters (found by review).
  auto name_ok = [](const std::string& n) {
    return !n.empty() && std::all_of(n.begin(), n.end(), [](char c) {
             return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
           });
  };
  // quantities = ["acceleration", "strain", "pressure"]: what a receiver records besides v, u.
  auto quantities = [](TableReader& r) {
    unsigned q = 0;
    if (const auto list = r.strings("quantities"))
      for (const std::string& name : *list) {
        if (name == "acceleration") q |= solver::kReceiverAcceleration;
        else if (name == "strain") q |= solver::kReceiverStrain;
        else if (name == "pressure") q |= solver::kReceiverPressure;
        else
          r.fail("quantities", "unknown quantity \"" + name + "\"; use \"acceleration\" (ax, ay "
                               "in m/s^2), \"strain\" (exx, eyy, exy) or \"pressure\" (Pa)");
      }
    return q;
  };
  for (std::size_t k = 0; k < receivers.size(); ++k) {
    const std::string p = strprintf("receiver.%zu", k);
    TableReader r(ctx, *receivers[k], p, "[[receiver]] " + std::to_string(k), "receiver");
    solver::Receiver rec;
    const auto name = r.string("name");
    if (!name) r.missing("name", "a name made of A-Z a-z 0-9 _ . -");
    if (name->size() > kMaxReceiverName)
      r.fail("name", strprintf("the name has %zu characters; at most %zu (it names the files "
                               "NAME.csv, NAME.su, NAME.sac)",
                               name->size(), kMaxReceiverName));
    if (!name_ok(*name))
      r.fail("name", "'" + *name + "' may only contain A-Z a-z 0-9 _ . - (it names a file)");
    rec.name = *name;
    const auto pos = r.vec2("position");
    if (!pos) r.missing("position", "[x, y] in m");
    rec.position = *pos;
    scene.receiver_on_surface.push_back(r.boolean_or_default("on_surface") ? 1 : 0);
    rec.quantities = quantities(r);
    r.finish();
    for (const solver::Receiver& other : scene.receivers)
      if (other.name == rec.name)
        ctx.fail(p + ".name", receivers[k], "receiver name '" + rec.name + "' is used twice");
    scene.receivers.push_back(rec);
    scene.receiver_keys.push_back(p + ".position");
  }

  // [[receiver_line]]: `count` receivers (or one every `spacing` m) from `from` to `to`, named
  // NAME01, NAME02, ... (zero-padded to the count's digits), after the [[receiver]] ones.
  const auto lines = top.tables("receiver_line");
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::string p = strprintf("receiver_line.%zu", k);
    TableReader r(ctx, *lines[k], p, "[[receiver_line]] " + std::to_string(k), "receiver_line");
    const auto name = r.string("name");
    if (!name) r.missing("name", "the prefix of the receivers' names: NAME01, NAME02, ...");
    if (!name_ok(*name))
      r.fail("name", "'" + *name + "' may only contain A-Z a-z 0-9 _ . - (it names files)");
    const auto from = r.vec2("from");
    if (!from) r.missing("from", "[x, y] in m: the first receiver");
    const auto to = r.vec2("to");
    if (!to) r.missing("to", "[x, y] in m: the last receiver");
    const double length = std::hypot(to->x - from->x, to->y - from->y);
    if (!(length > 0.0)) r.fail("to", "is the same point as `from`; a line needs two ends");
    const auto count = r.number("count");
    const auto spacing = r.number("spacing");
    if (count && spacing)
      r.fail("spacing", "give either count (receivers from `from` to `to`) or spacing (m between "
                        "receivers), not both");
    if (!count && !spacing)
      r.missing("count", "the number of receivers from `from` to `to` (or spacing in m)");
    constexpr double kMaxLineReceivers = 100000;
    std::size_t n = 0;
    if (count) {
      if (!(*count >= 2 && *count <= kMaxLineReceivers) || *count != std::floor(*count))
        r.fail("count", strprintf("must be a whole number from 2 to %g (one receiver: use "
                                  "[[receiver]])", kMaxLineReceivers));
      n = static_cast<std::size_t>(*count);
    } else {
      if (!(*spacing > 0.0)) r.fail("spacing", "must be > 0 m");
      // Every `spacing` m from `from`; `to` itself when the length is a whole number of spacings.
      const double steps = std::floor(length / *spacing * (1.0 + 1e-9) + 1e-9);
      if (steps + 1.0 > kMaxLineReceivers)
        r.fail("spacing", strprintf("gives %.0f receivers; at most %g: use a larger spacing",
                                    steps + 1.0, kMaxLineReceivers));
      n = static_cast<std::size_t>(steps) + 1;
    }
    const bool on_surface = r.boolean_or_default("on_surface");
    const unsigned q = quantities(r);
    r.finish();
    const int digits = static_cast<int>(std::to_string(n).size());
    for (std::size_t i = 0; i < n; ++i) {
      solver::Receiver rec;
      rec.name = strprintf("%s%0*zu", name->c_str(), digits, i + 1);
      if (rec.name.size() > kMaxReceiverName)
        r.fail("name", strprintf("the receivers' names have %zu characters; at most %zu",
                                 rec.name.size(), kMaxReceiverName));
      // Along the line: count: n - 1 equal steps from `from` to `to`; spacing: every spacing m.
      const double s = count ? static_cast<double>(i) / static_cast<double>(n - 1)
                             : static_cast<double>(i) * *spacing / length;
      rec.position = {from->x + s * (to->x - from->x), from->y + s * (to->y - from->y)};
      if (i + 1 == n && count) rec.position = *to;  // exactly the end given
      rec.quantities = q;
      for (const solver::Receiver& other : scene.receivers)
        if (other.name == rec.name)
          ctx.fail(p + ".name", lines[k], "receiver name '" + rec.name + "' of this line is used "
                                          "twice; choose another name prefix");
      scene.receivers.push_back(rec);
      scene.receiver_on_surface.push_back(on_surface ? 1 : 0);
      scene.receiver_keys.push_back(p + ".from");
    }
  }

  // [boundary]
  if (const toml::table* boundary = top.table("boundary")) {
    TableReader r(ctx, *boundary, "boundary", "[boundary]", "boundary");
    scene.absorbing = r.strings("absorbing");
    if (scene.absorbing && scene.domain_type != "gmsh") {
      // Checked here (not only by the geometry) so that the message has the file and line.
      const std::vector<std::string> sides =
          scene.domain_type == "box" ? std::vector<std::string>{"left", "right", "bottom", "top"}
                                     : std::vector<std::string>{"left", "right", "bottom"};
      std::string list;
      for (const std::string& side : sides) list += (list.empty() ? "\"" : ", \"") + side + "\"";
      for (std::size_t a = 0; a < scene.absorbing->size(); ++a) {
        const std::string& side = (*scene.absorbing)[a];
        if (std::find(sides.begin(), sides.end(), side) == sides.end()) {
          const std::string best = closest_word(side, sides);
          r.fail("absorbing", "'" + side + "' is not a side of a " + scene.domain_type +
                                  " domain" + (best.empty() ? "" : " (did you mean \"" + best + "\"?)") +
                                  "; use any of " + list +
                                  (scene.domain_type == "profile"
                                       ? " (the profile itself is the free surface)" : ""));
        }
        for (std::size_t b = 0; b < a; ++b)
          if ((*scene.absorbing)[b] == side) r.fail("absorbing", "side '" + side + "' is listed twice");
      }
    }
    scene.absorbing_width = r.number("width");
    scene.absorbing_wavelengths = r.number("width_wavelengths");
    if (scene.absorbing_width && scene.absorbing_wavelengths)
      r.fail("width_wavelengths", "give the sponge width either in m (width) or in dominant P "
                                  "wavelengths (width_wavelengths), not both");
    if (scene.absorbing_wavelengths && !(*scene.absorbing_wavelengths > 0.0 && *scene.absorbing_wavelengths <= 20.0))
      r.fail("width_wavelengths", "must lie in (0, 20] dominant P wavelengths");
    r.finish();
    if (scene.absorbing && scene.domain_type == "gmsh")
      r.fail("absorbing", "a gmsh model tags its boundary with physical curves named "
                          "\"free_surface\" and \"absorbing\"; remove [boundary] absorbing");
    const bool any_absorbing = scene.domain_type == "box"
                                   ? scene.absorbing && !scene.absorbing->empty()
                                   : !scene.absorbing || !scene.absorbing->empty();
    if (scene.absorbing_width && !any_absorbing)
      r.fail("width", "is set but no side is absorbing (boundary.absorbing is empty)");
    if (scene.absorbing_wavelengths && !any_absorbing)
      r.fail("width_wavelengths", "is set but no side is absorbing (boundary.absorbing is empty)");
    if (scene.absorbing_width && !(*scene.absorbing_width > 0.0)) r.fail("width", "must be > 0 m");
  }
  if (scene.domain_type == "box") scene.box.absorbing_sides = scene.absorbing.value_or(std::vector<std::string>{});
  if (scene.domain_type == "profile" && scene.absorbing) scene.profile.absorbing = *scene.absorbing;
  scene.profile.spacing = scene.spacing;

  // [output]
  scene.output_directory = "out/" + std::filesystem::path(path).stem().string();
  if (const toml::table* output = top.table("output")) {
    TableReader r(ctx, *output, "output", "[output]", "output");
    if (const auto d = r.string("directory")) {
      if (d->empty()) r.fail("directory", "must not be empty");
      scene.output_directory = *d;
    }
    scene.snapshot_interval = r.number_or_default("snapshot_interval");
    if (scene.snapshot_interval < 0.0) r.fail("snapshot_interval", "must be >= 0 s (0 = none)");
    scene.sample_interval = r.number("sample_interval");
    if (scene.sample_interval && !(*scene.sample_interval > 0.0))
      r.fail("sample_interval", "must be > 0 s");
    scene.energy_interval = r.number("energy_interval");
    if (scene.energy_interval && !(*scene.energy_interval > 0.0))
      r.fail("energy_interval", "must be > 0 s (the energy check is also the blow-up guard)");
    if (const auto fields = r.strings("snapshot_fields")) {
      Scene::SnapshotFields f{false, false, false, false};
      for (const std::string& name : *fields) {
        bool* flag = name == "velocity"       ? &f.velocity
                     : name == "displacement" ? &f.displacement
                     : name == "divergence"   ? &f.divergence
                     : name == "curl"         ? &f.curl
                                              : nullptr;
        if (!flag)
          r.fail("snapshot_fields", "'" + name + "' is not a snapshot field; use any of "
                                    "\"velocity\", \"displacement\", \"divergence\", \"curl\"");
        if (*flag) r.fail("snapshot_fields", "'" + name + "' is listed twice");
        *flag = true;
      }
      if (fields->empty())
        r.fail("snapshot_fields", "is empty; list at least one field, or set "
                                  "output.snapshot_interval = 0 for no snapshots");
      scene.snapshot_fields = f;
    }
    scene.remove_time_dispersion = r.boolean_or_default("remove_time_dispersion");
    if (scene.remove_time_dispersion) check_time_dispersion_removal(r, scene);
    if (scene.remove_time_dispersion && !scene.time_scheme_auto &&
        scene.time.scheme == solver::TimeScheme::fourth_order)
      r.fail("remove_time_dispersion",
             "removes Stormer-Verlet's time dispersion, and time.scheme = \"fourth_order\" has "
             "none of that kind (its time error is O(dt^4)): set time.scheme = \"verlet\", or "
             "remove output.remove_time_dispersion");
    if (const auto formats = r.strings("seismogram_formats")) {
      for (const std::string& name : *formats) {
        if (name == "su") scene.write_su = true;
        else if (name == "sac") scene.write_sac = true;
        else if (name != "csv")
          r.fail("seismogram_formats", "'" + name + "' is not a seismogram format; use any of "
                                       "\"csv\" (always written), \"su\", \"sac\"");
      }
    }
    r.finish();
  }

  // [checkpoint]
  {  // read also when absent, so that its defaults come from the key table
    const toml::table* given = top.table("checkpoint");
    TableReader r(ctx, given ? *given : kNoTable, "checkpoint", "[checkpoint]", "checkpoint");
    const double steps = r.number_or_default("every_steps");
    if (!(steps >= 0.0) || steps != std::floor(steps) || steps > 1e12)
      r.fail("every_steps", "must be a whole number of time steps >= 0 (0 = not by steps)");
    scene.checkpoint_every_steps = static_cast<std::size_t>(steps);
    scene.checkpoint_every_minutes = r.number_or_default("every_minutes");
    if (!(scene.checkpoint_every_minutes >= 0.0) || !std::isfinite(scene.checkpoint_every_minutes))
      r.fail("every_minutes", "must be >= 0 minutes of wall time (0 = not by time)");
    scene.checkpoint_keep_final = r.boolean_or_default("keep_final");
    r.finish();
  }
  top.finish();
  if (scene.time_scheme_auto) {
    if (scene.hpm_cpml) {
      scene.time.scheme = solver::TimeScheme::verlet;
      scene.time_scheme_reason = "auto: the C-PML (hpm.absorber) is integrated for Verlet";
    } else if (scene.remove_time_dispersion) {
      scene.time.scheme = solver::TimeScheme::verlet;
      scene.time_scheme_reason = "auto: output.remove_time_dispersion corrects Verlet's error";
    } else if (scene.hpm.stabiliser == solver::Stabiliser::kondo) {
      scene.time.scheme = solver::TimeScheme::verlet;
      scene.time_scheme_reason = "auto: with Kondo's stabiliser (waves slow) Verlet's time error "
                                 "(waves fast) makes the answer more accurate";
    } else {
      scene.time_scheme_reason = "auto: the most accurate with the dispersion-free stabiliser";
    }
  }
  return scene;
}

}  // namespace hpmseis::app
