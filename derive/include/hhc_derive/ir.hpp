// A small single-assignment IR for the emitter (docs/architecture.md, Habits: the wrenfold habit).
//
// GiNaC expressions are lowered into a hash-consed DAG: structurally equal subexpressions become
// one node, so common subexpressions are eliminated once over all outputs of a kernel (loads and
// Jacobians share temporaries). Operands of + and * are sorted by a structural hash computed from
// symbol names and constants, never by GiNaC's canonical order (which depends on symbol serials and
// the GiNaC version), so the emitted code depends only on the mathematics.
#pragma once

#include <ginac/ginac.h>

#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

namespace hhc::derive::ir {

enum class Op : std::uint8_t { Const, Input, Add, Mul, Neg, Div, Sqrt, Pow, Sin, Cos, Atan, Atan2, Abs, Sign };

struct Node {
  Op op;
  std::vector<int> args;
  double value = 0.0;   // Const, and the exponent of Pow
  int input = -1;       // Input
  std::uint64_t hash = 0;
};

struct OpCount {
  long add = 0, mul = 0, div = 0, sqrt = 0, trig = 0, pow = 0;
  long total() const { return add + mul + div + sqrt + trig + pow; }
  std::string str() const;
};

class Graph {
 public:
  explicit Graph(const std::vector<std::string>& input_names);

  int input(int i) const { return inputs_.at(static_cast<std::size_t>(i)); }
  int constant(double c);
  // Lower e; symbols must be bound in `env` (inputs and already-lowered stages).
  int lower(const GiNaC::ex& e);
  void bind(const GiNaC::ex& sym, int node) { env_[sym] = node; }

  const Node& node(int id) const { return nodes_.at(static_cast<std::size_t>(id)); }
  std::size_t size() const { return nodes_.size(); }
  const std::vector<std::string>& input_names() const { return names_; }

 private:
  int intern(Node n);
  int make(Op op, std::vector<int> args, double value = 0.0);
  int power(int base, const GiNaC::numeric& e);
  std::vector<Node> nodes_;
  std::vector<int> inputs_;
  std::vector<std::string> names_;
  std::map<std::string, int> interned_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> env_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> memo_;
};

// Straight-line code for a set of roots: the temporaries in emission order and the C++ text.
struct Listing {
  std::vector<std::string> lines;  // "const double t12 = t3 * t7;"
  OpCount ops;
};

class Printer {
 public:
  explicit Printer(const Graph& g) : g_(g) {}
  // Emit the nodes needed for `roots` that were not emitted by an earlier call.
  Listing emit(const std::vector<int>& roots, const std::string& indent);
  std::string ref(int id) const;  // the C++ expression naming node id (temp, input or literal)

 private:
  void visit(int id, Listing& out, const std::string& indent);
  std::string rhs(const Node& n) const;
  const Graph& g_;
  std::unordered_map<int, std::string> names_;
  int next_ = 0;
};

std::string literal(double c);

}  // namespace hhc::derive::ir
