// Internal: a checked view of one TOML table. Every key read is recorded; finish() rejects the rest.
#pragma once

#include "toml_checked.hpp"

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "hhc/case.hpp"

namespace hhc::detail {

class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string prefix);

  bool has(const std::string& key) const;
  std::optional<double> number(const std::string& key);
  double number_required(const std::string& key, const std::string& meaning);
  std::optional<long long> integer(const std::string& key);
  std::optional<std::string> string(const std::string& key);
  std::optional<TableReader> table(const std::string& key);
  // A number (uniform) or a table {x = [...], value = [...]}.
  std::optional<Distribution> distribution(const std::string& key);
  // An array of numbers.
  std::optional<std::vector<double>> numbers(const std::string& key);
  const toml::node* raw(const std::string& key);
  // Reject every key not read.
  void finish() const;

  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  [[noreturn]] void fail(const std::string& key, const std::string& expectation) const;
  const std::string& file() const { return file_; }

 private:
  const toml::table* table_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

}  // namespace hhc::detail
