// Modes you can follow (issue 16 item 5; docs/stability.md section 5): the identification of the
// structural exponents of one stability analysis with the vacuum (rotating, coupled) modes, and the
// tracking of the branches over a sweep (in mu or any other parameter) by continuation.
//
// Identification. Each exponent's participation in vacuum mode k (the participation factors of
// y_k and y*_k, label_exponents in augmented.hpp) is computed for every analysis: hover and Floquet,
// quasisteady, frozen H and full. The structural exponents are grouped into items (a conjugate pair,
// or two real exponents of one overdamped or locked mode) and the items are assigned to the vacuum
// modes by an optimal assignment (Hungarian method, min_cost_assignment): the assignment of largest
// total participation with at most one item per mode. So no two items carry the same mode and the
// branch names ("flap 1", "lag 2", ...: the vacuum mode's dominant motion and its count among the
// modes of that motion, branch_names) are unique within one analysis.
//
// Tracking. Over a sweep the exponents of step k are matched to those of step k - 1 by the
// similarity of the displacement part of their eigenvectors (MAC) plus their proximity in the
// complex plane, again by an optimal assignment; each branch keeps the name it had at the first
// step, whatever the per-step identification says later (veering, crossing frequencies).
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "hhc/response/augmented.hpp"
#include "hhc/response/periodic.hpp"

namespace hhc::response {

// Minimum-cost assignment of the rows of cost (r x c, r <= c) to distinct columns (Hungarian method,
// Kuhn-Munkres with potentials, O(r^2 c)): returns the column of each row. Throws
// std::invalid_argument when r > c or a cost is not finite.
std::vector<int> min_cost_assignment(const Eigen::MatrixXd& cost);

// Names of the vacuum modes' branches from their dominant motions (mode_labels): the motion and its
// count in mode order, e.g. {lag, flap, torsion, flap} -> {"lag 1", "flap 1", "torsion 1", "flap 2"}.
// An empty label gives "mode k".
std::vector<std::string> branch_names(const std::vector<std::string>& labels);

// Conjugate partner of each column of V (eigenvectors of a real matrix): the column whose
// complex conjugate it is (largest MAC with the conjugate, at least 1 - 1e-6), -1 for a real
// eigenvector (imaginary part below 1e-12 of the column's norm) or when none is found.
std::vector<int> conjugate_partners(const Eigen::MatrixXcd& V);

// Identification of the structural eigenvalues: pm (m x n) the participation of eigenvalue i in
// mode k, structural (n) which eigenvalues are structural, partner (n) conjugate_partners. Returns
// the mode (0-based) of each eigenvalue, -1 for the non-structural ones and for structural ones left
// over (only when there are more than 2m). Items: conjugate pairs (participation: the mean of the
// two) and pairs of real eigenvalues (grouped by their largest participation, then by value);
// assigned to modes by min_cost_assignment on -participation.
std::vector<int> assign_structural(const Eigen::MatrixXd& pm, const std::vector<bool>& structural,
                                   const std::vector<int>& partner);

// The physical branch of Floquet exponents. The imaginary part arg(multiplier)/(2 pi) + n is
// defined up to the integer n. Each identified exponent of vacuum mode k takes the n that brings it
// nearest the imaginary part of an eigenvalue of the psi-averaged system identified with the same
// mode (`averaged`: real/imag/mode of the averaged system's eigenvalues, identified by
// label_exponents). A mode's two exponents take the mode's two averaged eigenvalues, one each, in
// the pairing of smaller total distance; a tie (a frequency-locked pair of real multipliers) gives
// the larger multiplier the larger imaginary part. Exponents of a mode the averaged system does not
// identify (or not exactly two and two) keep their imaginary part. Needs multiplier_abs/_arg.
void place_on_branches(const std::vector<FloquetExponent*>& floquet, const std::vector<FloquetExponent>& averaged);
void place_on_branches(std::vector<FloquetExponent>& floquet, const std::vector<FloquetExponent>& averaged);

// The same rule for the full linearization's Floquet exponents (augmented_floquet's structural
// exponents, resolved ones): `averaged` = AugmentedFloquet::averaged, the structural eigenvalues of
// the averaged augmented matrix (16 azimuths, augmented_blocks/augmented_matrix) identified by
// label_exponents, which augmented_floquet computes about the same converged response (y, H);
// `structural` re-sorted by (mode, -imag) like split_exponents.
void place_full_on_branches(const std::vector<FloquetExponent>& averaged, std::vector<AugmentedExponent>& structural);

// The MAC |a^H b|^2 / (|a|^2 |b|^2) of two complex vectors (0 when one is zero).
double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b);

// One step of a sweep: the parameter value (e.g. mu) and the structural exponents of the analysis
// (FloquetExponent::branch, ::mode and ::shape set by the identification; any order; conjugates
// included or not).
struct SweepStep {
  double parameter = 0.0;
  std::vector<FloquetExponent> exponents;
};

struct TrackOptions {
  // Cost of matching exponent a (step k - 1) with b (step k): (1 - MAC(shape_a, shape_b)) +
  // proximity |lambda_a - lambda_b| (per rev). With 1: a frequency difference of 0.1 /rev weighs as
  // much as a MAC deficit of 0.1.
  double proximity = 1.0;
};

// A tracked branch point: the representative exponent of one branch at one step (of its two
// exponents the one with the larger real part, of a conjugate pair the one with imag >= 0; its
// imag is reported >= 0), its branch name carried by continuation, and the MAC with the branch's
// point at the previous step (1 at the first step).
struct TrackedPoint {
  double parameter = 0.0;
  std::string branch;        // the tracked name (the identification's name at the first step)
  std::string identified;    // the identification's name at this step (FloquetExponent::branch)
  FloquetExponent exponent;
  double mac = 1.0;
};

// Representatives of the branches of one analysis: one exponent per identified mode (as above),
// ordered by mode.
std::vector<FloquetExponent> branch_representatives(const std::vector<FloquetExponent>& exponents);

// Tracks the branches over the steps (in the given order): returns per step one TrackedPoint per
// branch, in the order of the branches at the first step. A step with fewer branches (a failed
// analysis: no exponents) is skipped (its list is empty) and the next is matched to the last step
// that had them. Branches appearing later than the first non-empty step get their identified name
// (made unique with a suffix " (new)").
std::vector<std::vector<TrackedPoint>> track_branches(const std::vector<SweepStep>& steps,
                                                      const TrackOptions& options = {});

}  // namespace hhc::response
