#include "contact/assembly.hh"

#include <chrono>
#include <stdexcept>

#include "contact/detail/fe_values.hh"
#include "contact/sparsity.hh"
#include "contact/stiffness.hh"
#include "solver/timer.hh"

namespace cmg::contact {
using solver::Clock;
using solver::seconds_since;

namespace {

void check_mesh(const grid::Mesh& mesh) {
  if (mesh.dim != grid::cell_dimension(mesh.cell_type))
    throw std::runtime_error(mesh_label(mesh) + ": dimension " + std::to_string(mesh.dim) +
                             " does not match its cells (" + grid::name(mesh.cell_type) + ")");
  if (static_cast<int>(mesh.cell_material.size()) != mesh.n_cells())
    throw std::runtime_error(mesh_label(mesh) + ": " + std::to_string(mesh.cell_material.size()) +
                             " material ids for " + std::to_string(mesh.n_cells()) + " cells");
  if (static_cast<int>(mesh.facet_tag.size()) != mesh.n_facets())
    throw std::runtime_error(mesh_label(mesh) + ": " + std::to_string(mesh.facet_tag.size()) + " facet tags for " +
                             std::to_string(mesh.n_facets()) + " facets");
}

// Checks the boundary names before any expensive work, so a typo in a
// parameter file fails at once.
void check_boundaries(const grid::Mesh& mesh, const std::vector<BoundaryCondition>& bcs) {
  for (const auto& bc : bcs) boundary_tag(mesh, bc.boundary);
}

// Records the wall time of each step into `timing` (if given), and the total.
class StepTimer {
 public:
  explicit StepTimer(AssemblyTiming* timing) : timing_(timing), start_(std::chrono::steady_clock::now()), t0_(start_) {}
  void lap(double AssemblyTiming::*step) {
    if (!timing_) return;
    timing_->*step = seconds_since(t0_);
    t0_ = std::chrono::steady_clock::now();
  }
  void done(const LinearSystem& s) {
    if (!timing_) return;
    timing_->total = seconds_since(start_);
    timing_->n_dofs = s.A.rows();
    timing_->nnz = s.A.nonZeros();
  }

 private:
  AssemblyTiming* timing_;
  std::chrono::steady_clock::time_point start_, t0_;
};

// The zero matrix on the mesh's block pattern, after the checks both
// problems share.
LinearSystem with_pattern(const grid::Mesh& mesh, const std::vector<BoundaryCondition>& bcs, int block_size,
                          StepTimer& timer) {
  check_mesh(mesh);
  check_boundaries(mesh, bcs);
  LinearSystem s;
  s.block_size = block_size;
  solver::Matrix pattern = stiffness_pattern(mesh, block_size);
  s.A.swap(pattern);  // no copy (see LinearSystem)
  timer.lap(&AssemblyTiming::pattern);
  return s;
}

// Loads, Dirichlet data and elimination: shared by both problems.
void finish(const grid::Mesh& mesh, const VectorExpression& f, const std::vector<BoundaryCondition>& bcs,
            LinearSystem& s, StepTimer& timer, long energy_offset_rows) {
  s.b = solver::Vector::Zero(s.A.rows());
  add_volume_load(mesh, f, s.block_size, s.b);
  add_neumann_load(mesh, bcs, s.block_size, s.b);
  timer.lap(&AssemblyTiming::loads);
  DirichletData d = dirichlet_data(mesh, bcs, s.block_size);
  s.energy_offset = apply_dirichlet(s.A, s.b, d.fixed, d.values, energy_offset_rows);
  s.fixed = std::move(d.fixed);
  s.dirichlet_values = std::move(d.values);
  timer.lap(&AssemblyTiming::dirichlet);
  timer.done(s);
}

}  // namespace

LinearSystem assemble_laplace(const grid::Mesh& mesh, const std::map<int, double>& conductivity_per_material,
                              const Expression& source, const std::vector<BoundaryCondition>& bcs,
                              AssemblyTiming* timing, long energy_offset_rows) {
  StepTimer timer(timing);
  LinearSystem s = with_pattern(mesh, bcs, 1, timer);
  add_laplace_stiffness(mesh, conductivity_per_material, s.A);
  timer.lap(&AssemblyTiming::stiffness);
  finish(mesh, VectorExpression{source}, bcs, s, timer, energy_offset_rows);
  return s;
}

LinearSystem assemble_elasticity(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                                 const VectorExpression& body_force, const std::vector<BoundaryCondition>& bcs,
                                 AssemblyTiming* timing, long energy_offset_rows) {
  StepTimer timer(timing);
  for (int c = mesh.dim; c < 3; ++c)
    if (!body_force[c].is_constant() || body_force[c].constant_value() != 0.0)
      throw std::runtime_error("body force has a component " + std::to_string(c + 1) + " in a " +
                               std::to_string(mesh.dim) + "D problem");
  LinearSystem s = with_pattern(mesh, bcs, mesh.dim, timer);
  add_elasticity_stiffness(mesh, per_material_id, s.A);
  timer.lap(&AssemblyTiming::stiffness);
  finish(mesh, body_force, bcs, s, timer, energy_offset_rows);
  return s;
}

AssemblyTiming time_elasticity_assembly(const grid::Mesh& mesh,
                                        const std::map<int, LinearElasticMaterial>& per_material_id,
                                        const VectorExpression& body_force, const std::vector<BoundaryCondition>& bcs,
                                        int n_matvecs) {
  AssemblyTiming t;
  LinearSystem s = assemble_elasticity(mesh, per_material_id, body_force, bcs, &t);
  solver::Vector x = solver::Vector::Ones(s.A.rows()), y(s.A.rows());
  y.noalias() = s.A * x;  // warm-up: page in the matrix
  const auto t1 = std::chrono::steady_clock::now();
  for (int k = 0; k < n_matvecs; ++k) {
    y.noalias() = s.A * x;
    x[k % x.size()] += 1e-3 * y[k % y.size()];  // keep the products from being elided
  }
  t.n_matvecs = n_matvecs;
  t.matvec = n_matvecs > 0 ? seconds_since(t1) / n_matvecs : 0.0;
  return t;
}

}  // namespace cmg::contact
