// The results of a `contactmg run` on its finest solved level: the summary
// of the JSON report (extrema, verification against an exact solution,
// contact figures) and the fields of the XDMF output.
#pragma once

#include <vector>

#include "apps/constrained_solve.hh"
#include "apps/json.hh"
#include "apps/problem_data.hh"
#include "apps/run_config.hh"
#include "apps/xdmf_writer.hh"
#include "contact/large_deformation.hh"
#include "grid/mesh.hh"

namespace cmg::apps {

/// max(a, b), NaN if either is (std::max(a, NaN) is a, std::max(NaN, b) NaN):
/// a NaN result must show as null in the report, never as a number.
double max_propagating_nan(double a, double b);
/// The "result" object of the report (without the contact figures); a
/// non-finite extremum is written as null (Json).
Json result_summary(const RunConfig& cfg, const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x,
                    double energy);
/// result.contact and result.active_dofs of a constrained run.
void add_contact_summary(const ConstrainedLevel& c, Json& result);
/// result.contact from a contact summary (null figures where the state or
/// the summary is not finite).
void add_contact_figures(const contact::ContactSummary& cs, bool finite_state, Json& result);
/// contact_pressure, contact_gap and contact_active at the contact nodes
/// `nodes` (summary entry i belongs to nodes[i]), 0 elsewhere.
void add_contact_fields(const grid::Mesh& mesh, const std::vector<int>& nodes, const contact::ContactSummary& cs,
                        std::vector<Field>& fields);
/// A large-deformation state: displacement, Cauchy stress and von Mises
/// (sets result.max_von_mises), the contact fields, material ids.
std::vector<Field> large_deformation_fields(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& u,
                                            const contact::ContactState* contact, Json& result);
/// Displacement (or solution), stress and von Mises (elastic), contact
/// pressure, gap and active set or the active set, material ids. Sets
/// result.max_von_mises for elastic problems.
std::vector<Field> solution_fields(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x,
                                   const ConstrainedLevel* constrained, Json& result);
/// Only the displacement (or solution): the per-level output.
std::vector<Field> displacement_field(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x);

}  // namespace cmg::apps
