#pragma once
// The table of every scene key (docs/scene.md): its table, type, unit, default and meaning.
// The parser reads only keys listed here (a key it asks for that is missing from the table is
// an internal error), checks every key of a scene file against it before reading a table (so a
// typo such as `Vs` or `[particle]` is reported as such, with the closest known key, instead of
// as a missing key), takes the constant defaults from it, and `hpmseis keys` prints it.
#include <string>
#include <vector>

namespace hpmseis::app {

struct SceneKey {
  const char* table;    ///< "" (top level), "domain", "material" (an array of tables), ...
  const char* key;      ///< "vp"
  const char* type;     ///< "number", "integer", "string", "boolean", "[x, y]", "[string]", ...
  const char* unit;     ///< "m/s", "s", "" (none)
  bool required;
  const char* default_text;  ///< as shown; a constant one ("0.5", "\"mps\"", "true") is parsed
  const char* meaning;
};

/// Every key, in the order of docs/scene.md.
const std::vector<SceneKey>& scene_keys();

/// The keys of one table ("" for the top level); empty for a table the list does not know.
std::vector<const SceneKey*> keys_of(const std::string& table);

/// The entry of table.key, or nullptr.
const SceneKey* find_scene_key(const std::string& table, const std::string& key);

/// True for the top-level entries that are tables ([domain]) or arrays of tables ([[source]]).
bool is_table_key(const SceneKey& k);
/// "[domain]", "[[source]]" or the key itself.
std::string key_display(const SceneKey& k);

/// The constant default of table.key as a number / string / boolean; std::logic_error when the
/// entry is missing or its default is not such a constant (a bug in the table or its caller).
double default_number(const std::string& table, const std::string& key);
std::string default_string(const std::string& table, const std::string& key);
bool default_boolean(const std::string& table, const std::string& key);

/// Of `candidates`, the one closest to `word` by edit distance ignoring case, if it is close
/// enough to be a likely typo (at most 1 edit for words of up to 5 characters, 2 up to 11,
/// else 3); "" otherwise.
std::string closest_word(const std::string& word, const std::vector<std::string>& candidates);

/// The listing of `hpmseis keys`: one line per key, "table.key", type, unit, default, meaning;
/// array-of-table keys as "source.N.f0" (N counted from 0, as --set takes them).
std::string scene_key_listing();

}  // namespace hpmseis::app
