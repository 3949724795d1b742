// Writes include/flexlink/arm/generated/kernels.hpp: straight-line B(q) and h(q, qd) kernels
// (arm/generated_kernel.hpp) for a list of fixed arm sizes.
//   flexlink_generate_kernels OUTPUT [SIZES...]     SIZES like 2x2 (uniform) or 2:3,1 (per link)
// The pattern of each size is the symbolic expansion of inertia_terms.hpp with every physical
// constant nonzero and generic (hub inertias, tip masses, payload inertia), so it contains the
// pattern of every arm of that size; Arm checks this at setup.
#include <algorithm>
#include <cctype>
#include <flexlink/arm/inertia_table.hpp>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using flexlink::InertiaTable;
using flexlink::LinkInertiaData;

std::vector<int> parseSizes(const std::string& text) {
  std::vector<int> sizes;
  const auto x = text.find('x');
  if (x != std::string::npos) {
    const int n = std::stoi(text.substr(0, x)), m = std::stoi(text.substr(x + 1));
    sizes.push_back(n);
    sizes.insert(sizes.end(), static_cast<std::size_t>(n), m);
    return sizes;
  }
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("size '" + text + "': use 2x2 or 2:3,1");
  sizes.push_back(std::stoi(text.substr(0, colon)));
  std::stringstream modes(text.substr(colon + 1));
  for (std::string m; std::getline(modes, m, ',');) sizes.push_back(std::stoi(m));
  if (static_cast<int>(sizes.size()) != sizes[0] + 1) {
    throw std::invalid_argument("size '" + text + "': one mode count per link");
  }
  return sizes;
}

/// Generic, all-nonzero link data of the given sizes (values only need to avoid cancellation).
InertiaTable genericTable(const std::vector<int>& sizes) {
  const int n = sizes[0];
  std::vector<LinkInertiaData> links;
  int offset = n;
  for (int i = 0; i < n; ++i) {
    const int m = sizes[static_cast<std::size_t>(i) + 1];
    LinkInertiaData L;
    L.length = 0.71 + 0.13 * i;
    L.mass = 1.17 + 0.31 * i;
    L.firstMoment = 0.43 + 0.05 * i;
    L.secondMoment = 0.29 + 0.07 * i;
    L.tipPointMass = 0.23 + 0.11 * i;
    L.hubInertia = 0.013 + 0.021 * i;
    L.tipValue = Eigen::VectorXd::LinSpaced(m, 0.31, 0.93);
    L.tipSlope = Eigen::VectorXd::LinSpaced(m, 0.57, -1.37);
    L.v = Eigen::VectorXd::LinSpaced(m, 0.111, 0.203);
    L.w = Eigen::VectorXd::LinSpaced(m, 0.071, 0.137);
    L.z = Eigen::MatrixXd::Constant(m, m, 0.0131) + Eigen::MatrixXd::Identity(m, m);
    L.offset = offset;
    offset += m;
    links.push_back(L);
  }
  return InertiaTable::compile(flexlink::expandInertia(links, 0.057, offset), n, offset);
}

/// "a + b + c" wrapped at about 96 columns with a continuation indent.
std::string joinSum(const std::vector<std::string>& parts, std::size_t indent) {
  if (parts.empty()) return "0.0";
  std::string out, line;
  std::size_t column = indent;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string piece = (i == 0 ? "" : " + ") + parts[i];
    if (column + line.size() + piece.size() > 98 && !line.empty()) {
      out += line + "\n" + std::string(8, ' ');
      column = 8;
      line = parts[i];
      line.insert(0, "+ ");
    } else {
      line += piece;
    }
  }
  return out + line;
}

/// The sum of `parts` as a balanced tree of additions, "(a + b) + (c + d)": its dependency
/// chain grows with log2 of the number of terms, not linearly; wrapped like joinSum.
std::string balancedSum(const std::vector<std::string>& parts, std::size_t indent) {
  std::vector<std::string> level = parts;
  while (level.size() > 2) {
    std::vector<std::string> next;
    for (std::size_t i = 0; i + 1 < level.size(); i += 2) {
      next.push_back("(" + level[i] + " + " + level[i + 1] + ")");
    }
    if (level.size() % 2) next.push_back(level.back());
    level = next;
  }
  return joinSum(level, indent);
}

std::string indexList(const std::vector<int>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += (i == 0 ? "" : (i % 20 == 0 ? ",\n      " : ", ")) + std::to_string(values[i]);
  }
  return out;
}

/// A function body as local declarations and statements; declarations that nothing uses are
/// dropped (so the generated code compiles warning-free).
class Body {
 public:
  void local(const std::string& name, const std::string& value) {
    for (const auto& existing : locals_) {
      if (existing.first == name) return;  // declared once
    }
    locals_.push_back({name, value});
  }
  void statement(const std::string& text) { statements_.push_back(text); }
  std::string text(const std::vector<std::string>& parameters) const {
    std::string tail;
    for (const auto& st : statements_) tail += "    " + st + "\n";
    std::vector<std::string> kept;
    std::string used = tail;
    for (auto it = locals_.rbegin(); it != locals_.rend(); ++it) {
      if (!mentions(used, it->first)) continue;
      const std::string lhs = "    const double " + it->first + " = ";
      const std::string line = lhs + it->second + ";\n";
      kept.push_back(line);
      used += line;
    }
    std::string head;
    for (const auto& p : parameters) {
      if (!mentions(used, p)) head += "    static_cast<void>(" + p + ");\n";
    }
    for (auto it = kept.rbegin(); it != kept.rend(); ++it) head += *it;
    return head + tail;
  }

 private:
  static bool mentions(const std::string& text, const std::string& name) {
    auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    for (std::size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
      const bool before = at == 0 || !word(text[at - 1]);
      const bool after = at + name.size() >= text.size() || !word(text[at + name.size()]);
      if (before && after) return true;
    }
    return false;
  }
  std::vector<std::pair<std::string, std::string>> locals_;
  std::vector<std::string> statements_;
};

void writeKernel(std::ostream& out, const std::vector<int>& sizes) {
  const InertiaTable t = genericTable(sizes);
  const int N = t.coordinates, n = t.links, T = t.trigSize, P = t.pairs;
  std::string key = std::to_string(sizes[0]), label = std::to_string(sizes[0]) + " links, modes";
  for (std::size_t i = 1; i < sizes.size(); ++i) {
    key += ", " + std::to_string(sizes[i]);
    label += " " + std::to_string(sizes[i]);
  }
  auto at = [](const std::vector<int>& v, int i) { return v[static_cast<std::size_t>(i)]; };
  std::vector<int> upper, basis;
  for (int e = 0; e < t.entries(); ++e) {
    for (int s = at(t.entryStart, e); s < at(t.entryStart, e + 1); ++s) {
      upper.push_back(t.upperIndexOf(e));
      basis.push_back(at(t.basisIndex, s));
    }
  }
  const int terms = static_cast<int>(upper.size());
  const auto I = [](int i) { return std::to_string(i); };
  // Basis function beta_idx = trig_i d_j (inertia_table.hpp) as factors of named locals:
  // c<p>, s<p> = cos, sin of relative angle p; q<a>, v<a> = q(a), qd(a); w<p> = d phi_p / dt.
  const auto trigName = [&](int i) {
    return i == 0 ? std::string() : (i % 2 ? "c" : "s") + I((i - 1) / 2);
  };
  const auto deltaName = [&](int j) { return j == 0 ? std::string() : "q" + I(n + j - 1); };
  const auto times = [](const std::string& a, const std::string& b) {
    return a.empty() ? b : (b.empty() ? a : a + " * " + b);
  };
  const auto rateOf = [&](int idx) {  // d beta_idx / dt, empty if identically 0
    const int i = idx % T, j = idx / T;
    const int p = (i - 1) / 2;
    const std::string trigRate =
        i == 0 ? "" : (i % 2 ? "-s" + I(p) + " * w" + I(p) : "c" + I(p) + " * w" + I(p));
    if (j == 0) return trigRate;
    const std::string deltaRate = times(trigName(i), "v" + I(n + j - 1));
    return i == 0 ? deltaRate : "(" + trigRate + " * " + deltaName(j) + " + " + deltaRate + ")";
  };
  auto declareInputs = [&](Body& body, bool rates) {
    for (int p = 0; p < P; ++p) {
      body.local("c" + I(p), "t[" + I(1 + 2 * p) + "]");
      body.local("s" + I(p), "t[" + I(2 + 2 * p) + "]");
    }
    for (int a = n; a < N; ++a) body.local("q" + I(a), "q(" + I(a) + ")");
    if (!rates) return;
    for (int a = 0; a < N; ++a) body.local("v" + I(a), "qd(" + I(a) + ")");
    for (int p = 0; p < P; ++p) {
      std::vector<std::string> links;
      for (int k = at(t.pairU, p); k < at(t.pairV, p); ++k) links.push_back("v" + I(k));
      body.local("w" + I(p), joinSum(links, 20));
    }
  };

  out << "\n// " << label << ": N = " << N << ", " << t.entries() << " entries, " << terms
      << " coefficients, basis of " << t.basisSize << ".\n";
  out << "template <>\nstruct GeneratedKernel<ArmSizes<" << key << ">> {\n";
  out << "  static constexpr bool available = true;\n";
  out << "  static constexpr int coordinates = " << N << ";\n";
  out << "  static constexpr int trigSize = " << T << ";\n";
  out << "  static constexpr int terms = " << terms << ";\n";
  out << "  static constexpr std::array<int, terms> upper = {\n      " << indexList(upper)
      << "};\n";
  out << "  static constexpr std::array<int, terms> basis = {\n      " << indexList(basis)
      << "};\n\n";

  // trig = (1, cos phi_p, sin phi_p, ...), phi_(u,v) = phi_(u,v-1) + theta_v: one sinCos per
  // joint (core/sincos.hpp: inline, a short chain at the head of the kernel).
  {
    out << "  template <class DerivedQ>\n"
        << "  static void angles(const Eigen::MatrixBase<DerivedQ>& q, double* t) noexcept {\n"
        << "    t[0] = 1.0;\n";
    if (P == 0) out << "    static_cast<void>(q);\n";
    for (int v = 2; v <= n; ++v) {
      const int adjacent = InertiaTable::pairIndex(v - 1, v);
      out << "    detail::sinCos(q(" << v - 1 << "), t[" << 2 + 2 * adjacent << "], t["
          << 1 + 2 * adjacent << "]);\n";
      for (int u = 1; u < v - 1; ++u) {
        const int before = InertiaTable::pairIndex(u, v - 1), p = InertiaTable::pairIndex(u, v);
        const std::string c = "t[" + I(1 + 2 * before) + "]", sn = "t[" + I(2 + 2 * before) + "]";
        const std::string ca = "t[" + I(1 + 2 * adjacent) + "]",
                          sa = "t[" + I(2 + 2 * adjacent) + "]";
        out << "    t[" << 1 + 2 * p << "] = " << c << " * " << ca << " - " << sn << " * " << sa
            << ";\n"
            << "    t[" << 2 + 2 * p << "] = " << sn << " * " << ca << " + " << c << " * " << sa
            << ";\n";
      }
    }
    out << "  }\n\n";
  }

  // B(q) (eq. 32): every entry of the upper triangle, mirrored, as balanced sums (B heads the
  // serial chain of forward dynamics: its entries, the Schur complement, its division, the solve).
  std::map<std::pair<int, int>, int> entryOf;
  for (int e = 0; e < t.entries(); ++e) entryOf[{at(t.entryRow, e), at(t.entryCol, e)}] = e;
  {
    Body body;
    declareInputs(body, false);
    for (int r = 0; r < N; ++r) {
      for (int c = r; c < N; ++c) {
        const auto it = entryOf.find({r, c});
        std::vector<std::string> parts;
        if (it != entryOf.end()) {
          for (int s = at(t.entryStart, it->second); s < at(t.entryStart, it->second + 1); ++s) {
            const int idx = at(t.basisIndex, s);
            const std::string factor = times(trigName(idx % T), deltaName(idx / T));
            const bool product = idx % T != 0 && idx / T != 0;  // shared by the entries
            if (product) body.local("b" + I(idx), factor);
            parts.push_back(times("k[" + I(s) + "]", product ? "b" + I(idx) : factor));
          }
        }
        const std::string lhs =
            r == c ? "B(" + I(r) + ", " + I(c) + ") = "
                   : "B(" + I(r) + ", " + I(c) + ") = B(" + I(c) + ", " + I(r) + ") = ";
        body.statement(lhs + balancedSum(parts, lhs.size() + 4) + ";");
      }
    }
    out << "  template <class DerivedQ, class DerivedB>\n"
        << "  static void inertia(const double* k, const double* t, const "
           "Eigen::MatrixBase<DerivedQ>& q,\n"
        << "                      Eigen::MatrixBase<DerivedB>& B) noexcept {\n"
        << body.text({"k", "t", "q"}) << "  }\n\n";
  }

  // h(q, qd) = Bdot qd - 1/2 d(qd^T B qd)/dq (eq. 26), in two passes over the entries with a
  // changing Bdot, each in accumulate form (few live values):
  //   1. W<idx> += k p_ac, p = half the weight of B_ac in qd^T B qd (the rates alone: these sums
  //      head the serial chain rates -> h -> solve; a sum of more than 12 terms in two halves);
  //   2. hd<a> += Bdot_ac qd_c, Bdot_ac = sum of k r<idx> (r: the basis functions' rates).
  {
    Body body;
    declareInputs(body, true);
    std::vector<bool> usedBasis(static_cast<std::size_t>(t.basisSize), false);
    for (const int idx : basis) usedBasis[static_cast<std::size_t>(idx)] = true;
    std::vector<std::vector<std::string>> weightParts(static_cast<std::size_t>(t.basisSize));
    std::vector<int> varying;
    for (int e = 0; e < t.entries(); ++e) {
      bool changes = false;
      for (int s = at(t.entryStart, e); s < at(t.entryStart, e + 1); ++s) {
        const int idx = at(t.basisIndex, s);
        if (idx == 0) continue;
        changes = true;
        weightParts[static_cast<std::size_t>(idx)].push_back("k[" + I(s) + "]");
      }
      if (changes) varying.push_back(e);
    }
    constexpr std::size_t longSum = 12;
    std::vector<std::size_t> added(static_cast<std::size_t>(t.basisSize), 0);
    for (int idx = 1; idx < t.basisSize; ++idx) {
      const std::size_t count = weightParts[static_cast<std::size_t>(idx)].size();
      if (count > 0) body.statement("double W" + I(idx) + " = 0.0;");
      if (count > longSum) body.statement("double W" + I(idx) + "b = 0.0;");
    }
    for (const int e : varying) {
      const int a = at(t.entryRow, e), c = at(t.entryCol, e);
      std::string block = "{  // B_" + I(a) + "_" + I(c) + "\n      const double p = " +
                          (a == c ? "0.5 * v" + I(a) + " * v" + I(a) : "v" + I(a) + " * v" + I(c)) +
                          ";\n";
      for (int s = at(t.entryStart, e); s < at(t.entryStart, e + 1); ++s) {
        const int idx = at(t.basisIndex, s);
        if (idx == 0) continue;
        const std::size_t count = weightParts[static_cast<std::size_t>(idx)].size();
        const bool second = count > longSum && added[static_cast<std::size_t>(idx)]++ >= count / 2;
        block += "      W" + I(idx) + (second ? "b" : "") + " += k[" + I(s) + "] * p;\n";
      }
      body.statement(block + "    }");
    }
    for (int idx = 1; idx < t.basisSize; ++idx) {
      if (weightParts[static_cast<std::size_t>(idx)].size() > longSum)
        body.statement("W" + I(idx) + " += W" + I(idx) + "b;");
    }
    // (a compiler barrier: the second pass loads its coefficients again instead of the compiler
    // keeping them from the first, which would spill them)
    if (!varying.empty()) body.statement("std::atomic_signal_fence(std::memory_order_seq_cst);");
    for (int idx = 1; idx < t.basisSize; ++idx) {
      if (usedBasis[static_cast<std::size_t>(idx)])
        body.statement("const double r" + I(idx) + " = " + rateOf(idx) + ";");
    }
    for (int a = 0; a < N; ++a) body.statement("double hd" + I(a) + " = 0.0;");
    for (const int e : varying) {
      const int a = at(t.entryRow, e), c = at(t.entryCol, e);
      std::vector<std::string> parts;
      for (int s = at(t.entryStart, e); s < at(t.entryStart, e + 1); ++s) {
        const int idx = at(t.basisIndex, s);
        if (idx != 0) parts.push_back("k[" + I(s) + "] * r" + I(idx));
      }
      std::string block = "{  // B_" + I(a) + "_" + I(c) +
                          "\n      const double d = " + joinSum(parts, 22) + ";\n      hd" + I(a) +
                          " += d * v" + I(c) + ";\n";
      if (a != c) block += "      hd" + I(c) + " += d * v" + I(a) + ";\n";
      body.statement(block + "    }");
    }
    const auto weight = [&](int i, int j) {
      const int idx = j * T + i;
      return idx > 0 && !weightParts[static_cast<std::size_t>(idx)].empty() ? "W" + I(idx)
                                                                            : std::string();
    };
    for (int p = 0; p < P; ++p) {  // G<p> = 1/2 d(qd^T B qd) / d phi_p
      std::vector<std::string> cosParts, sinParts;
      for (int j = 0; j < t.basisSize / T; ++j) {
        if (!weight(1 + 2 * p, j).empty())
          cosParts.push_back(times(weight(1 + 2 * p, j), deltaName(j)));
        if (!weight(2 + 2 * p, j).empty())
          sinParts.push_back(times(weight(2 + 2 * p, j), deltaName(j)));
      }
      body.statement("const double G" + I(p) + " = c" + I(p) + " * (" + joinSum(sinParts, 24) +
                     ") - s" + I(p) + " * (" + joinSum(cosParts, 24) + ");");
    }
    for (int a = 0; a < N; ++a) {
      std::vector<std::string> grad;
      if (a < n) {
        for (int p = 0; p < P; ++p) {
          if (at(t.pairU, p) <= a && a < at(t.pairV, p)) grad.push_back("G" + I(p));
        }
      } else {
        for (int i = 0; i < T; ++i) {
          if (!weight(i, a - n + 1).empty())
            grad.push_back(times(weight(i, a - n + 1), trigName(i)));
        }
      }
      std::string value = "hd" + I(a);
      if (!grad.empty()) value += " - (" + joinSum(grad, 24) + ")";
      body.statement("h(" + I(a) + ") = " + value + ";");
    }
    out << "  template <class DerivedQ, class DerivedV, class DerivedH>\n"
        << "  static void bias(const double* k, const double* t, const "
           "Eigen::MatrixBase<DerivedQ>& q,\n"
        << "                   const Eigen::MatrixBase<DerivedV>& qd, Eigen::MatrixBase<DerivedH>& "
           "h) noexcept {\n"
        << body.text({"k", "t", "q", "qd"}) << "  }\n";
  }

  // C(q, qd) = (Bdot + X - X^T) / 2 with X = d(B qd)/dq (the Christoffel symbols of eq. 26):
  //   z<idx>_<a> = (d B / d beta_idx qd)_a, from the entries holding basis function idx;
  //   X(:, theta_l) = sum over the pairs p whose angle holds theta_l of y<p>, y<p> the
  //   derivative along phi_p: sum over j of d_j (c_p z(sin p, j) - s_p z(cos p, j));
  //   X(:, delta_j) = sum over i of trig_i z(i, j); Bdot_ac = sum of k r<idx>.
  {
    Body body;
    declareInputs(body, true);
    std::map<std::pair<int, int>, std::vector<std::string>> zParts;  // (idx, a) -> terms
    for (int e = 0; e < t.entries(); ++e) {
      const int a = at(t.entryRow, e), c = at(t.entryCol, e);
      for (int s = at(t.entryStart, e); s < at(t.entryStart, e + 1); ++s) {
        const int idx = at(t.basisIndex, s);
        if (idx == 0) continue;
        zParts[{idx, a}].push_back("k[" + I(s) + "] * v" + I(c));
        if (a != c) zParts[{idx, c}].push_back("k[" + I(s) + "] * v" + I(a));
      }
    }
    const auto z = [&](int idx, int a) {
      return zParts.count({idx, a}) ? "z" + I(idx) + "_" + I(a) : std::string();
    };
    for (const auto& [key, parts] : zParts)
      body.local("z" + I(key.first) + "_" + I(key.second), joinSum(parts, 24));
    std::map<std::pair<int, int>, std::string> rate;  // (a, c), a <= c -> Bdot_ac
    for (int e = 0; e < t.entries(); ++e) {
      const int a = at(t.entryRow, e), c = at(t.entryCol, e);
      std::vector<std::string> parts;
      for (int s = at(t.entryStart, e); s < at(t.entryStart, e + 1); ++s) {
        const int idx = at(t.basisIndex, s);
        if (idx == 0) continue;
        body.local("r" + I(idx), rateOf(idx));
        parts.push_back("k[" + I(s) + "] * r" + I(idx));
      }
      if (parts.empty()) continue;
      const std::string name = "d" + I(std::min(a, c)) + "_" + I(std::max(a, c));
      body.local(name, joinSum(parts, 24));
      rate[{std::min(a, c), std::max(a, c)}] = name;
    }
    const int deflectionSlots = t.basisSize / T;
    for (int p = 0; p < P; ++p) {
      for (int a = 0; a < N; ++a) {
        std::vector<std::string> sinParts, cosParts;
        for (int j = 0; j < deflectionSlots; ++j) {
          const std::string zs = z(j * T + 2 + 2 * p, a), zc = z(j * T + 1 + 2 * p, a);
          if (!zs.empty()) sinParts.push_back(times(zs, deltaName(j)));
          if (!zc.empty()) cosParts.push_back(times(zc, deltaName(j)));
        }
        std::string value;
        if (!sinParts.empty()) value = "c" + I(p) + " * (" + joinSum(sinParts, 24) + ")";
        if (!cosParts.empty()) value += " - s" + I(p) + " * (" + joinSum(cosParts, 24) + ")";
        if (!value.empty()) body.local("y" + I(p) + "_" + I(a), value);
      }
    }
    std::vector<std::vector<std::string>> X(static_cast<std::size_t>(N),
                                            std::vector<std::string>(static_cast<std::size_t>(N)));
    for (int a = 0; a < N; ++a) {
      for (int l = 0; l < N; ++l) {
        std::vector<std::string> parts;
        if (l < n) {
          for (int p = 0; p < P; ++p) {
            if (at(t.pairU, p) <= l && l < at(t.pairV, p)) {
              // (y<p>_<a> is declared only if it has terms)
              bool has = false;
              for (int j = 0; j < deflectionSlots && !has; ++j)
                has = !z(j * T + 1 + 2 * p, a).empty() || !z(j * T + 2 + 2 * p, a).empty();
              if (has) parts.push_back("y" + I(p) + "_" + I(a));
            }
          }
        } else {
          const int j = l - n + 1;
          for (int i = 0; i < T; ++i) {
            const std::string zi = z(j * T + i, a);
            if (!zi.empty()) parts.push_back(times(zi, trigName(i)));
          }
        }
        if (parts.empty()) continue;
        const std::string name = "x" + I(a) + "_" + I(l);
        body.local(name, joinSum(parts, 24));
        X[static_cast<std::size_t>(a)][static_cast<std::size_t>(l)] = name;
      }
    }
    for (int b = 0; b < N; ++b) {
      for (int a = 0; a < N; ++a) {
        std::string value;
        const auto it = rate.find({std::min(a, b), std::max(a, b)});
        if (it != rate.end()) value = it->second;
        const std::string& xab = X[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
        const std::string& xba = X[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)];
        if (a != b) {
          if (!xab.empty()) value += (value.empty() ? "" : " + ") + xab;
          if (!xba.empty()) value += " - " + xba;
        }
        body.statement("C(" + I(a) + ", " + I(b) + ") = " +
                       (value.empty() ? std::string("0.0") : "0.5 * (" + value + ")") + ";");
      }
    }
    out << "\n  template <class DerivedQ, class DerivedV, class DerivedC>\n"
        << "  static void coriolis(const double* k, const double* t, const "
           "Eigen::MatrixBase<DerivedQ>& q,\n"
        << "                       const Eigen::MatrixBase<DerivedV>& qd, "
           "Eigen::MatrixBase<DerivedC>& C) noexcept {\n"
        << body.text({"k", "t", "q", "qd"}) << "  }\n";
  }
  out << "};\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: flexlink_generate_kernels OUTPUT [SIZES...]\n";
    return 2;
  }
  std::vector<std::string> sizes;
  for (int i = 2; i < argc; ++i) sizes.emplace_back(argv[i]);
  if (sizes.empty()) {  // the sizes shipped in the library
    for (int n = 1; n <= 2; ++n) {
      for (int m = 1; m <= 5; ++m) sizes.push_back(std::to_string(n) + "x" + std::to_string(m));
    }
    for (int m = 1; m <= 3; ++m) sizes.push_back("3x" + std::to_string(m));
  }
  try {
    std::ostringstream out;
    out << "/// \\file\n/// Generated by src/tools/generate_kernels.cpp (target "
           "flexlink_generate_kernels); do not\n"
        << "/// edit. Kernels of generated_kernel.hpp for the arm sizes";
    for (const auto& s : sizes) out << " " << s;
    out << ".\n/// Regenerate: cmake --build BUILD --target flexlink_generate_kernels &&\n"
        << "///   BUILD/src/tools/flexlink_generate_kernels "
           "include/flexlink/arm/generated/kernels.hpp\n"
        << "// clang-format off\n#pragma once\n\n"
        << "#include <atomic>\n#include <cmath>\n\n#include \"flexlink/arm/generated_kernel.hpp\"\n"
        << "#include \"flexlink/core/sincos.hpp\"\n\nnamespace flexlink {\n";
    std::string list;  // the sizes as types, for arms whose sizes are known at run time
    for (const auto& s : sizes) {
      const std::vector<int> parsed = parseSizes(s);
      writeKernel(out, parsed);
      list += list.empty() ? "\n    ArmSizes<" : ",\n    ArmSizes<";
      for (std::size_t i = 0; i < parsed.size(); ++i) {
        list += (i ? ", " : "") + std::to_string(parsed[i]);
      }
      list += ">";
    }
    out << "\n/// Every size above, in this order (generatedKernelIndex, visitGeneratedKernel).\n"
        << "using GeneratedKernelSizes = ArmSizeList<" << list << ">;\n"
        << "\n}  // namespace flexlink\n// clang-format on\n";
    std::ofstream file(argv[1]);
    file << out.str();
    if (!file) throw std::runtime_error(std::string("cannot write ") + argv[1]);
  } catch (const std::exception& e) {
    std::cerr << "flexlink_generate_kernels: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
