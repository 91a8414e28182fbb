#include "hhc_derive/ir.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace hhc::derive::ir {

namespace {

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}
std::uint64_t fnv(std::uint64_t h, const std::string& s) { return fnv(h, s.data(), s.size()); }

bool commutative(Op op) { return op == Op::Add || op == Op::Mul; }

}  // namespace

std::string OpCount::str() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%ld add, %ld mul, %ld div, %ld sqrt, %ld trig, %ld pow (total %ld)",
                add, mul, div, sqrt, trig, pow, total());
  return buf;
}

std::string literal(double c) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", c);
  std::string s(buf);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

Graph::Graph(const std::vector<std::string>& input_names) : names_(input_names) {
  for (std::size_t i = 0; i < input_names.size(); ++i) {
    Node n{Op::Input, {}, 0.0, static_cast<int>(i), 0};
    n.hash = fnv(fnv(1469598103934665603ULL, "in:"), input_names[i]);
    inputs_.push_back(intern(n));
  }
}

int Graph::intern(Node n) {
  std::string key;
  key.reserve(16 + 8 * n.args.size());
  key.push_back(static_cast<char>(n.op));
  key.append(reinterpret_cast<const char*>(&n.value), sizeof n.value);
  key.append(reinterpret_cast<const char*>(&n.input), sizeof n.input);
  for (int a : n.args) key.append(reinterpret_cast<const char*>(&a), sizeof a);
  auto it = interned_.find(key);
  if (it != interned_.end()) return it->second;
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(std::move(n));
  interned_.emplace(std::move(key), id);
  return id;
}

int Graph::constant(double c) {
  if (c == 0.0) c = 0.0;  // no negative zero
  Node n{Op::Const, {}, c, -1, 0};
  n.hash = fnv(fnv(1469598103934665603ULL, "c:"), &c, sizeof c);
  return intern(n);
}

int Graph::make(Op op, std::vector<int> args, double value) {
  // Canonical signs, so that the emitted code does not depend on which of -(a - b) and (b - a)
  // GiNaC happened to build (its choice follows its internal term order, which varies):
  //  * negations and negative constants are pulled out of products, quotients and odd functions;
  //  * a sum is stored with its leading term (smallest structural hash of the unsigned term)
  //    positive, the overall sign going to an outer negation.
  auto is_neg = [&](int a) { return nodes_[static_cast<std::size_t>(a)].op == Op::Neg; };
  auto strip = [&](int a) { return nodes_[static_cast<std::size_t>(a)].args[0]; };
  switch (op) {
    case Op::Neg:
      if (is_neg(args[0])) return strip(args[0]);
      if (nodes_[static_cast<std::size_t>(args[0])].op == Op::Const)
        return constant(-nodes_[static_cast<std::size_t>(args[0])].value);
      break;
    case Op::Mul: {
      bool neg = false;
      for (int& a : args) {
        if (is_neg(a)) {
          neg = !neg;
          a = strip(a);
        } else if (nodes_[static_cast<std::size_t>(a)].op == Op::Const &&
                   nodes_[static_cast<std::size_t>(a)].value < 0) {
          neg = !neg;
          a = constant(-nodes_[static_cast<std::size_t>(a)].value);
        }
      }
      std::vector<int> kept;
      for (int a : args)
        if (!(nodes_[static_cast<std::size_t>(a)].op == Op::Const && nodes_[static_cast<std::size_t>(a)].value == 1.0))
          kept.push_back(a);
      if (kept.empty()) kept.push_back(constant(1.0));
      if (neg) return make(Op::Neg, {make(Op::Mul, kept)});
      args = kept;
      break;
    }
    case Op::Div:
      if (is_neg(args[0])) return make(Op::Neg, {make(Op::Div, {strip(args[0]), args[1]})});
      if (is_neg(args[1])) return make(Op::Neg, {make(Op::Div, {args[0], strip(args[1])})});
      break;
    case Op::Sin:
    case Op::Atan:
    case Op::Sign:
      if (is_neg(args[0])) return make(Op::Neg, {make(op, {strip(args[0])})});
      break;
    case Op::Cos:
    case Op::Abs:
      if (is_neg(args[0])) return make(op, {strip(args[0])});
      break;
    case Op::Add: {
      // x + (-x) cancels: distinct GiNaC symbols can lower to one node (the restore kernels' f(1) - f(0),
      // docs/ordering.md 6.5, share most gradients), and such a pair would make the sign choice
      // below a tie that GiNaC's run-dependent operand order decides.
      {
        auto opposite = [&](int a, int b) {
          const Node& nb = nodes_[static_cast<std::size_t>(b)];
          const Node& na = nodes_[static_cast<std::size_t>(a)];
          return (nb.op == Op::Neg && nb.args[0] == a) || (na.op == Op::Neg && na.args[0] == b);
        };
        std::vector<bool> gone(args.size(), false);
        bool any = false;
        for (std::size_t i = 0; i < args.size(); ++i) {
          if (gone[i]) continue;
          for (std::size_t j = i + 1; j < args.size(); ++j)
            if (!gone[j] && opposite(args[i], args[j])) {
              gone[i] = gone[j] = any = true;
              break;
            }
        }
        if (any) {
          std::vector<int> kept;
          for (std::size_t i = 0; i < args.size(); ++i)
            if (!gone[i]) kept.push_back(args[i]);
          if (kept.empty()) return constant(0.0);
          if (kept.size() == 1) return kept[0];
          return make(Op::Add, kept);
        }
      }
      // Leading term: smallest hash of the unsigned term (ties: the node id order is irrelevant
      // because equal hashes mean equal structure up to collisions).
      auto negative = [&](int a) {
        const Node& n = nodes_[static_cast<std::size_t>(a)];
        return n.op == Op::Neg || (n.op == Op::Const && n.value < 0);
      };
      auto unsigned_hash = [&](int a) {
        const Node& n = nodes_[static_cast<std::size_t>(a)];
        if (n.op == Op::Neg) return nodes_[static_cast<std::size_t>(n.args[0])].hash;
        if (n.op == Op::Const && n.value < 0) return nodes_[static_cast<std::size_t>(constant(-n.value))].hash;
        return n.hash;
      };
      std::size_t lead = 0;
      for (std::size_t i = 1; i < args.size(); ++i)
        if (unsigned_hash(args[i]) < unsigned_hash(args[lead])) lead = i;
      if (args.size() > 1 && negative(args[lead])) {
        for (int& a : args) a = make(Op::Neg, {a});
        return make(Op::Neg, {make(Op::Add, args)});
      }
      break;
    }
    default: break;
  }
  if (commutative(op)) {
    std::stable_sort(args.begin(), args.end(), [&](int a, int b) {
      const auto ha = nodes_[static_cast<std::size_t>(a)].hash, hb = nodes_[static_cast<std::size_t>(b)].hash;
      return ha != hb ? ha < hb : a < b;
    });
    if (args.size() == 1) return args[0];
  }
  Node n{op, std::move(args), value, -1, 0};
  std::uint64_t h = fnv(1469598103934665603ULL, &n.op, sizeof n.op);
  h = fnv(h, &n.value, sizeof n.value);
  for (int a : n.args) h = fnv(h, &nodes_[static_cast<std::size_t>(a)].hash, sizeof(std::uint64_t));
  n.hash = h;
  return intern(std::move(n));
}

int Graph::power(int base, const GiNaC::numeric& e) {
  if (e.is_integer()) {
    const long n = e.to_long();
    if (n == 0) return constant(1.0);
    if (n < 0) return make(Op::Div, {constant(1.0), power(base, GiNaC::numeric(-n))});
    if (n == 1) return base;
    if (n <= 8) {  // square-and-multiply with shared squares
      int half = power(base, GiNaC::numeric(n / 2));
      int sq = make(Op::Mul, {half, half});
      return (n % 2) ? make(Op::Mul, {sq, base}) : sq;
    }
    return make(Op::Pow, {base}, static_cast<double>(n));
  }
  if ((2 * e).is_integer()) {  // half-integer exponents via sqrt
    const long twice = (2 * e).to_long();
    if (twice < 0) return make(Op::Div, {constant(1.0), power(base, GiNaC::numeric(-twice, 2))});
    int r = make(Op::Sqrt, {base});
    if (twice > 1) r = make(Op::Mul, {r, power(base, GiNaC::numeric((twice - 1) / 2))});
    return r;
  }
  return make(Op::Pow, {base}, e.to_double());
}

int Graph::lower(const GiNaC::ex& e) {
  if (auto it = memo_.find(e); it != memo_.end()) return it->second;
  if (auto it = env_.find(e); it != env_.end()) return it->second;
  int id = -1;
  if (GiNaC::is_a<GiNaC::numeric>(e)) {
    const auto& n = GiNaC::ex_to<GiNaC::numeric>(e);
    if (!n.is_real()) throw std::runtime_error("ir: complex constant");
    id = constant(n.to_double());
  } else if (GiNaC::is_a<GiNaC::symbol>(e)) {
    throw std::runtime_error("ir: unbound symbol " + GiNaC::ex_to<GiNaC::symbol>(e).get_name());
  } else if (GiNaC::is_a<GiNaC::add>(e)) {
    std::vector<int> a;
    for (std::size_t i = 0; i < e.nops(); ++i) a.push_back(lower(e.op(i)));
    id = make(Op::Add, a);
  } else if (GiNaC::is_a<GiNaC::mul>(e)) {
    std::vector<int> a;
    for (std::size_t i = 0; i < e.nops(); ++i) a.push_back(lower(e.op(i)));
    id = make(Op::Mul, a);
  } else if (GiNaC::is_a<GiNaC::power>(e)) {
    const GiNaC::ex b = e.op(0), x = e.op(1);
    if (!GiNaC::is_a<GiNaC::numeric>(x)) throw std::runtime_error("ir: symbolic exponent");
    id = power(lower(b), GiNaC::ex_to<GiNaC::numeric>(x));
  } else if (GiNaC::is_a<GiNaC::function>(e)) {
    const std::string fn = GiNaC::ex_to<GiNaC::function>(e).get_name();
    if (fn == "sin") id = make(Op::Sin, {lower(e.op(0))});
    else if (fn == "cos") id = make(Op::Cos, {lower(e.op(0))});
    else if (fn == "atan") id = make(Op::Atan, {lower(e.op(0))});
    else if (fn == "atan2") id = make(Op::Atan2, {lower(e.op(0)), lower(e.op(1))});
    else if (fn == "abs") id = make(Op::Abs, {lower(e.op(0))});
    else if (fn == "csgn") id = make(Op::Sign, {lower(e.op(0))});  // real sign (ordered kernels)
    else throw std::runtime_error("ir: unsupported function " + fn);
  } else {
    throw std::runtime_error(std::string("ir: unsupported expression class ") +
                             GiNaC::ex_to<GiNaC::basic>(e).class_name());
  }
  memo_.emplace(e, id);
  return id;
}

std::string Printer::ref(int id) const {
  const Node& n = g_.node(id);
  if (n.op == Op::Const) {
    std::string s = literal(n.value);
    return n.value < 0 ? "(" + s + ")" : s;
  }
  if (n.op == Op::Input) return g_.input_names()[static_cast<std::size_t>(n.input)];
  auto it = names_.find(id);
  if (it == names_.end()) throw std::logic_error("ir: node referenced before emission");
  return it->second;
}

std::string Printer::rhs(const Node& n) const {
  auto a = [&](std::size_t i) { return ref(n.args[i]); };
  std::string s;
  switch (n.op) {
    case Op::Add:
      for (std::size_t i = 0; i < n.args.size(); ++i) {
        const Node& c = g_.node(n.args[i]);
        if (c.op == Op::Neg) s += (i ? " - " : "-") + ref(c.args[0]);
        else s += (i ? " + " : "") + a(i);
      }
      return s;
    case Op::Mul:
      for (std::size_t i = 0; i < n.args.size(); ++i) s += (i ? " * " : "") + a(i);
      return s;
    case Op::Neg: return "-" + a(0);
    case Op::Div: return a(0) + " / " + a(1);
    case Op::Sqrt: return "std::sqrt(" + a(0) + ")";
    case Op::Pow: return "std::pow(" + a(0) + ", " + literal(n.value) + ")";
    case Op::Sin: return "std::sin(" + a(0) + ")";
    case Op::Cos: return "std::cos(" + a(0) + ")";
    case Op::Atan: return "std::atan(" + a(0) + ")";
    case Op::Atan2: return "std::atan2(" + a(0) + ", " + a(1) + ")";
    case Op::Abs: return "std::fabs(" + a(0) + ")";
    case Op::Sign: return "(" + a(0) + " > 0.0 ? 1.0 : (" + a(0) + " < 0.0 ? -1.0 : 0.0))";
    default: throw std::logic_error("ir: rhs of a leaf");
  }
}

void Printer::visit(int id, Listing& out, const std::string& indent) {
  const Node& n = g_.node(id);
  if (n.op == Op::Const || n.op == Op::Input || names_.count(id)) return;
  for (int c : n.args) {
    const Node& cn = g_.node(c);
    // A negation feeding an addition is folded into a subtraction: emit its operand instead.
    if (n.op == Op::Add && cn.op == Op::Neg) visit(cn.args[0], out, indent);
    else visit(c, out, indent);
  }
  const std::string name = "t" + std::to_string(next_++);
  out.lines.push_back(indent + "const double " + name + " = " + rhs(n) + ";");
  names_[id] = name;
  const long k = static_cast<long>(n.args.size());
  switch (n.op) {
    case Op::Add: {
      out.ops.add += k - 1;
      break;
    }
    case Op::Mul: out.ops.mul += k - 1; break;
    case Op::Neg: out.ops.add += 1; break;
    case Op::Div: out.ops.div += 1; break;
    case Op::Sqrt: out.ops.sqrt += 1; break;
    case Op::Pow: out.ops.pow += 1; break;
    case Op::Abs: out.ops.add += 1; break;
    case Op::Sign: out.ops.add += 1; break;
    default: out.ops.trig += 1; break;
  }
}

Listing Printer::emit(const std::vector<int>& roots, const std::string& indent) {
  Listing out;
  for (int r : roots) visit(r, out, indent);
  return out;
}

}  // namespace hhc::derive::ir
