// Reading of TOML parameter files (toml11) with strict checking, in the
// manner of deal.II's ParameterHandler: every key is declared once (KeyDecl:
// type, default, range, help) and read through a ParameterSection, which
// takes the default and the check from the declaration; a key that nobody
// reads is an error, and every error names the file, the line and the key.
//
// Command-line overrides `--set section.key=value` are merged into the
// parsed tree before reading (value parsed as TOML, else taken as a string).
//
// Every read is recorded (ConfigRecord: the key's dotted path, the value the
// run uses, and whether it came from the default, the file or --set), so that
// `contactmg run --print-config` can write the effective configuration as a
// parameter file (config_as_toml) and `contactmg help` can list the keys.
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <toml.hpp>
#include <variant>
#include <vector>

namespace cmg::apps {

/// An error in the user's input (parameter file, mesh, command line):
/// `contactmg` reports it and exits with status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A number or an expression string (muParser syntax in x, y, z).
using ScalarInput = std::variant<double, std::string>;

/// The value of a key as the run uses it.
using KeyValue = std::variant<bool, long, double, std::string, std::vector<ScalarInput>>;

enum class KeyType { boolean, integer, number, string, scalar, scalar_array, file };

/// Bounds of a numeric key; empty: any value.
struct Limits {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  bool contains(double v) const;
  std::string text() const;  ///< "(0, 1)", ">= 1", ... (empty without bounds)
};
Limits at_least(double min);  ///< [min, inf)
Limits above(double min);     ///< (min, inf)
Limits closed_interval(double min, double max);
Limits open_interval(double min, double max);

/// One key of a parameter file, declared once: the reader takes its default,
/// its range and its allowed values from here, `contactmg help` prints it.
struct KeyDecl {
  /// Dotted path; "N" stands for the index of a [[...]] entry, "NAME" for a
  /// name chosen in the file: "boundary.N.x", "materials.NAME.young".
  std::string path;
  KeyType type = KeyType::number;
  std::optional<KeyValue> fallback;  ///< the default; none: required (or see default_note)
  std::string help;                  ///< one line
  Limits limits;
  std::vector<std::string> choices;  ///< allowed strings (empty: any)
  std::size_t max_entries = 0;       ///< scalar_array: 1..max_entries entries
  /// A default that depends on other keys, or what an absent key means; the
  /// reader then passes its fallback itself.
  std::string default_note;

  /// scalar_array: the entries are names, not numbers or expressions (they
  /// are not parsed as expressions when read).
  bool names = false;

  KeyDecl note(std::string text) && {
    default_note = std::move(text);
    return std::move(*this);
  }
  KeyDecl of_names() && {
    names = true;
    return std::move(*this);
  }
};

KeyDecl boolean_key(std::string path, bool fallback, std::string help);
KeyDecl integer_key(std::string path, std::optional<long> fallback, std::string help, Limits limits = {});
KeyDecl number_key(std::string path, std::optional<double> fallback, std::string help, Limits limits = {});
KeyDecl string_key(std::string path, std::optional<std::string> fallback, std::string help,
                   std::vector<std::string> choices = {});
KeyDecl scalar_key(std::string path, std::optional<ScalarInput> fallback, std::string help);
KeyDecl array_key(std::string path, std::size_t max_entries, std::optional<std::vector<ScalarInput>> fallback,
                  std::string help);
/// A file name, relative to the parameter file's directory (required).
KeyDecl file_key(std::string path, std::string help);

/// The declarations whose path matches `query` component by component ("N"
/// matches an index, "NAME" any name); a query shorter than a path matches as
/// its prefix ("solver"), an empty query matches all.
std::vector<const KeyDecl*> matching_keys(const std::vector<KeyDecl>& keys, const std::string& query);
/// `contactmg help [QUERY]`: type, default, range and help of the matching
/// keys. Throws InputError when none matches.
std::string describe_keys(const std::vector<KeyDecl>& keys, const std::string& query);

/// One part of a dotted path; `index`: the entry number of a [[...]] list.
struct PathPart {
  std::string name;
  bool index = false;
};

enum class KeySource { default_value, file, override };

/// One key the reader read: its path, the value the run uses, its source.
struct ConfigEntry {
  std::vector<PathPart> path;
  KeyValue value;
  KeySource source = KeySource::default_value;
  int line = 0;                ///< source file: the line in the parameter file
  std::string dotted() const;  ///< "boundary.0.y"
};

/// The effective configuration, in the order of reading.
struct ConfigRecord {
  std::vector<ConfigEntry> entries;
  std::set<std::vector<std::string>> overridden;  ///< paths given by --set (their subtrees too)
  bool is_overridden(const std::vector<PathPart>& path) const;
  const ConfigEntry* find(const std::string& dotted) const;  ///< nullptr: not read
};

/// The record as a parameter file: every key with its value (numbers in
/// shortest round-trip form) and its source as a trailing comment (`# default`,
/// `# file:LINE`, `# --set`). `header` becomes its leading comment lines.
std::string config_as_toml(const ConfigRecord& record, const std::string& header = "");

/// A parameter file as parsed, with the --set overrides merged in.
struct ParameterFile {
  toml::value root;
  std::string file;
  std::set<std::vector<std::string>> overridden;  ///< paths of the overrides (indices normalised)
};

class ParameterSection {
 public:
  /// A table without declarations or record (reads as before: fallbacks from the caller).
  ParameterSection(const toml::value& table, std::string path, std::string file);
  /// The whole file; every key read must be declared in `keys` (lent, must outlive the sections).
  ParameterSection(const ParameterFile& parsed, const std::vector<KeyDecl>& keys);

  // A read takes the declared default unless the caller gives one (allowed
  // only where the declaration has a default_note: defaults that depend on
  // other keys), checks the declared range or choices, and records the value.
  bool has(const std::string& key) const;
  double number(const std::string& key, std::optional<double> fallback = std::nullopt);
  /// A number, or one of the declared number key's `choices` (words that
  /// stand for a rule instead of a value: solver.tolerance = "discretization").
  std::variant<double, std::string> number_or_choice(const std::string& key);
  long integer(const std::string& key, std::optional<long> fallback = std::nullopt);
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt,
                     const std::vector<std::string>& allowed = {});
  ScalarInput scalar(const std::string& key, std::optional<ScalarInput> fallback = std::nullopt);
  /// An array of numbers/expressions of length 1..max_length (declared: max_entries; 0 entries where the
  /// default is empty).
  std::vector<ScalarInput> scalar_array(const std::string& key, std::size_t max_length = 0,
                                        std::optional<std::vector<ScalarInput>> fallback = std::nullopt);
  /// A file name relative to the parameter file's directory, returned as that path (lexically normal); the
  /// record holds its absolute path, so that a printed configuration works from anywhere.
  std::string file_path(const std::string& key);
  ParameterSection section(const std::string& key);  ///< required sub-table
  std::optional<ParameterSection> optional_section(const std::string& key);
  /// The sub-table, or an empty one if absent: its keys then take their defaults (and are recorded).
  ParameterSection section_or_empty(const std::string& key);
  std::vector<ParameterSection> table_array(const std::string& key);  ///< [[key]] entries (may be empty)
  std::vector<std::string> keys() const;                              ///< all keys of this table, sorted

  /// Throws InputError if a key of this table was never read.
  void check_all_used() const;
  /// "file:line: [path] key: message" for a key of this table.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  /// The keys read so far (all sections of the file; empty for a table without record).
  const ConfigRecord& record() const;

 private:
  ParameterSection(const toml::value& table, std::string path, const ParameterSection& parent,
                   std::vector<PathPart> record_path);
  const toml::value& get(const std::string& key) const;
  std::string where(const toml::value& v) const;
  std::string display(const std::string& key) const;
  const KeyDecl* declared(const std::string& key, KeyType type) const;
  std::vector<std::string> declared_keys_here() const;
  void check_expression(const std::string& key, const ScalarInput& value) const;
  template <class T>
  std::optional<T> fallback_of(const KeyDecl* decl, const std::string& key, std::optional<T> given) const;
  void check_limits(const KeyDecl* decl, const std::string& key, double value) const;
  void record(const std::string& key, KeyValue value, bool from_table);

  const toml::value* table_;
  std::string path_;
  std::string file_;
  mutable std::set<std::string> used_;
  const std::vector<KeyDecl>* declarations_ = nullptr;  ///< lent; null: no declarations
  std::shared_ptr<ConfigRecord> record_;                ///< shared by all sections of one file
  std::vector<PathPart> record_path_;                   ///< this table's path in the record ("boundary", "0")
};

/// Parse a parameter file and apply overrides ("a.b=value"). Throws
/// InputError with file and line on syntax errors.
ParameterFile parse_parameter_file(const std::string& file, const std::vector<std::string>& overrides);

}  // namespace cmg::apps
