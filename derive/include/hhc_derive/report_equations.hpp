// Faithful transcription of the report's printed equations into GiNaC (docs/architecture.md, Validation ladder,
// rung 1 and rung 4: "the transcription committed first with its OCR ambiguities flagged").
//
// These are the equations AS PRINTED in the report (as far as the OCR lets us read them), not
// as derived: nothing here is "fixed" to agree with a derivation. Every OCR ambiguity carries an
// OcrNote with the raw fragment, the reading chosen and the alternatives. docs/report-equations.md
// lists the notes and the results of the internal-consistency checks of
// tests/test_derive_transcription.cpp.
//
// Notation: the report's bars (nondimensional) are dropped; its star (d/dpsi) is the registry's
// suffix _d, its double star _dd (registry.hpp). All symbols come from the registry.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

namespace hhc::derive {

struct OcrNote {
  std::string fragment;      // raw OCR text (LaTeX fragment as it appears in the report file)
  std::string reading;       // the reading transcribed
  std::string alternatives;  // other readings, and why the chosen one was preferred
};

struct Transcribed {
  std::string eqn;       // report equation number, e.g. "4.44"
  std::string quantity;  // "U_z1" (U_z'), "U_y1", "U_z1_d", "U_y1_d", "P_za", ..., or the integral name
  GiNaC::ex expr;
  std::vector<OcrNote> notes;
};

// 4.41 (V_EA_x1, V_EA_y1, V_EA_z1: V_EA/(Omega l) in the primed system), 4.42 (V_A_x1, V_A_y1,
// V_A_z1: V_A/(Omega l)), 4.44 (U_z1), 4.45 (U_y1), 4.46 (U_z1_d), 4.47 (U_y1_d).
std::vector<Transcribed> transcribed_velocities();

// 5.12-5.28: cross-section integrals; quantity = "int rho y0 dA", "int rho y0 ydot0 dA", ...
// (ydot0 = d(y0)/dpsi, yddot0 = d2(y0)/dpsi2). The second 5.20 is named "int rho y0 yddot0 dA".
std::vector<Transcribed> transcribed_section_integrals();

// 4.53 (P_za), 4.54 (P_ya), 4.55 (q_xa), with F1..F7 substituted as printed below 4.55.
std::vector<Transcribed> transcribed_explicit_aero();

// The printed brace groups of 4.53-4.55, whose sums are transcribed_explicit_aero():
// "P_za:H" (H{...}), "P_za:circ" (1/2{...}), "P_za:nc" (bR/2{...}); "P_ya:H", "P_ya:circ"
// (first -1/2{...}), "P_ya:nc" (second -1/2{...}), "P_ya:drag" (-C_D0/a{...}); "q_xa:H",
// "q_xa:circ" (x_A/2{...}), "q_xa:nc" (1/2{...}). Used by the internal-consistency checks.
std::vector<Transcribed> transcribed_explicit_aero_parts();

// 5.29-5.34 (P_xi, P_yi, P_zi, q_xi, q_yi, q_zi).
std::vector<Transcribed> transcribed_explicit_inertia();

// F1..F7 as printed below Eqn 4.55 (index 1..7; index 0 unused).
std::vector<GiNaC::ex> report_F();

// Look up one transcribed quantity in a list (throws std::out_of_range if absent).
const Transcribed& find_transcribed(const std::vector<Transcribed>& list, const std::string& quantity);

}  // namespace hhc::derive
