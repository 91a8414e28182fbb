#include "reader.hpp"

#include <fmt/format.h>

#include <cmath>

namespace hhc::detail {

TableReader::TableReader(const toml::table& table, std::string file, std::string prefix)
    : table_(&table), file_(std::move(file)), prefix_(std::move(prefix)) {}

bool TableReader::has(const std::string& key) const { return table_->contains(key); }

void TableReader::fail(const std::string& key, const std::string& expectation) const {
  throw InputError(file_, path(key), expectation);
}

const toml::node* TableReader::raw(const std::string& key) {
  used_.insert(key);
  return table_->get(key);
}

std::optional<double> TableReader::number(const std::string& key) {
  const toml::node* n = raw(key);
  if (n == nullptr) return std::nullopt;
  double v = 0.0;
  if (const auto* f = n->as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    fail(key, "a number");
  }
  if (!std::isfinite(v)) fail(key, "a finite number");
  return v;
}

double TableReader::number_required(const std::string& key, const std::string& meaning) {
  auto v = number(key);
  if (!v) fail(key, fmt::format("a number ({}), but the key is missing", meaning));
  return *v;
}

std::optional<long long> TableReader::integer(const std::string& key) {
  const toml::node* n = raw(key);
  if (n == nullptr) return std::nullopt;
  const auto* i = n->as_integer();
  if (i == nullptr) fail(key, "an integer");
  return i->get();
}

std::optional<std::string> TableReader::string(const std::string& key) {
  const toml::node* n = raw(key);
  if (n == nullptr) return std::nullopt;
  const auto* s = n->as_string();
  if (s == nullptr) fail(key, "a string");
  return s->get();
}

std::optional<TableReader> TableReader::table(const std::string& key) {
  const toml::node* n = raw(key);
  if (n == nullptr) return std::nullopt;
  const auto* t = n->as_table();
  if (t == nullptr) fail(key, "a table");
  return TableReader(*t, file_, path(key));
}

static std::vector<double> number_array(const TableReader& r, const toml::node* n, const std::string& key) {
  const auto* a = n ? n->as_array() : nullptr;
  if (a == nullptr) r.fail(key, "an array of numbers");
  std::vector<double> out;
  for (const auto& e : *a) {
    if (const auto* f = e.as_floating_point()) {
      out.push_back(f->get());
    } else if (const auto* i = e.as_integer()) {
      out.push_back(static_cast<double>(i->get()));
    } else {
      r.fail(key, "an array of numbers");
    }
    if (!std::isfinite(out.back())) r.fail(key, "finite numbers");
  }
  return out;
}

std::optional<Distribution> TableReader::distribution(const std::string& key) {
  const toml::node* n = table_->get(key);
  if (n == nullptr) {
    used_.insert(key);
    return std::nullopt;
  }
  if (n->is_number()) return Distribution::uniform(*number(key));
  if (!n->is_table()) fail(key, "a number (uniform) or a table {x = [...], value = [...]}");
  auto sub = *table(key);
  Distribution d;
  if (!sub.has("x") || !sub.has("value")) {
    fail(key, "a table with both arrays 'x' (stations x0/l from 0 to 1) and 'value'");
  }
  d.x = number_array(sub, sub.raw("x"), "x");
  d.value = number_array(sub, sub.raw("value"), "value");
  sub.finish();
  if (d.x.size() != d.value.size() || d.x.size() < 2) {
    fail(key, "arrays 'x' and 'value' of equal length, at least 2");
  }
  if (std::abs(d.x.front()) > 1e-12 || std::abs(d.x.back() - 1.0) > 1e-12) {
    fail(key + ".x", "stations covering the blade: first 0, last 1 (x0/l)");
  }
  for (std::size_t i = 1; i < d.x.size(); ++i) {
    if (!(d.x[i] > d.x[i - 1])) fail(key + ".x", "strictly increasing stations");
  }
  return d;
}

std::optional<std::vector<double>> TableReader::numbers(const std::string& key) {
  const toml::node* n = raw(key);
  if (n == nullptr) return std::nullopt;
  return number_array(*this, n, key);
}

void TableReader::finish() const {
  for (const auto& [k, v] : *table_) {
    const std::string name(k.str());
    if (used_.count(name) == 0) fail(name, "no such key here (unknown key; see docs/cases.md)");
  }
}

}  // namespace hhc::detail
