#include "contact/hyperelastic_energy.hh"

#include <Eigen/LU>  // determinant
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "contact/detail/element_kernels.hh"

namespace cmg::contact {

namespace {

using namespace detail;

enum class Want { energy, gradient, hessian, gradient_and_hessian };

// H = Σ_a u_a ⊗ ∇N_a at a quadrature point (3×3; zero third row and column in 2D).
template <int D, int NN>
Tensor displacement_gradient(const solver::Vector& u, const DofMap& dofs, const int* nodes, const double (&g)[NN][D]) {
  Tensor H = Tensor::Zero();
  for (int a = 0; a < NN; ++a)
    for (int i = 0; i < D; ++i) {
      const double ua = u[dofs.dof(nodes[a], i)];
      for (int j = 0; j < D; ++j) H(i, j) += ua * g[a][j];
    }
  return H;
}

// One loop for the three quantities: the element state H = Σ_a u_a ⊗ ∇N_a
// (3×3, zero third row and column in 2D: plane strain) at each quadrature
// point, then W, P or C of the cell's material.
template <int D, int NN>
void hyperelastic_kernel(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                         const solver::Vector& u, Want want, HyperelasticEvaluation* eval, solver::Vector* gradient,
                         solver::Matrix* hessian) {
  const auto ref = reference_gradients<D, NN>(mesh.cell_type);
  MaterialCache<HyperelasticMaterial> material(mesh, materials);
  const DofMap dofs(mesh.n_nodes(), D);
  double energy = 0.0, min_det = std::numeric_limits<double>::infinity();
  int inverted = -1;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int* nodes = mesh.cells.data() + static_cast<size_t>(c) * NN;
    const HyperelasticMaterial& m = material(mesh.cell_material[c]);
    double x[NN][D], g[NN][D], K[NN * D][NN * D] = {}, r[NN * D] = {};
    load_coordinates<D, NN>(mesh, nodes, x);
    for (int q = 0; q < ref.n_q; ++q) {
      const double w = physical_gradients(ref, q, x, g);
      if (!(w > 0.0) || !std::isfinite(w)) throw degenerate(mesh, c);
      const Tensor H = displacement_gradient<D, NN>(u, dofs, nodes, g);
      const double det = (Tensor::Identity() + H).determinant();
      min_det = std::min(min_det, det);
      if (!(det > 0.0) && inverted < 0) inverted = c;
      if (want == Want::energy) {
        energy += w * std::visit([&](const auto& mat) { return mat.energy_density(H); }, m);
        continue;
      }
      if (!(det > 0.0))
        throw std::domain_error(mesh_label(mesh) + ": cell " + std::to_string(c) +
                                " is inverted at this state (det F = " + std::to_string(det) +
                                "): the energy's derivatives are not defined there");
      if (want == Want::gradient || want == Want::gradient_and_hessian) {
        const Tensor P = std::visit([&](const auto& mat) { return Tensor(mat.first_derivative(H)); }, m);
        for (int a = 0; a < NN; ++a)
          for (int i = 0; i < D; ++i) {
            double s = 0.0;
            for (int j = 0; j < D; ++j) s += P(i, j) * g[a][j];
            r[a * D + i] += w * s;
          }
        if (want == Want::gradient) continue;
      }
      const Tangent C = std::visit([&](const auto& mat) { return Tangent(mat.second_derivative(H)); }, m);
      // K_(a,i),(b,k) = w Σ_jl C_(ij),(kl) g_a,j g_b,l: first t_(a,i),(k,l) = Σ_j g_a,j C_(ij),(kl).
      for (int a = 0; a < NN; ++a)
        for (int i = 0; i < D; ++i) {
          double t[D][D] = {};
          for (int k = 0; k < D; ++k)
            for (int l = 0; l < D; ++l)
              for (int j = 0; j < D; ++j) t[k][l] += g[a][j] * C(3 * i + j, 3 * k + l);
          for (int b = a; b < NN; ++b)
            for (int k = 0; k < D; ++k) {
              double s = 0.0;
              for (int l = 0; l < D; ++l) s += t[k][l] * g[b][l];
              K[a * D + i][b * D + k] += w * s;
            }
        }
    }
    if (want == Want::gradient || want == Want::gradient_and_hessian) {
      for (int a = 0; a < NN; ++a)
        for (int i = 0; i < D; ++i) (*gradient)[dofs.dof(nodes[a], i)] += r[a * D + i];
    }
    if (want == Want::hessian || want == Want::gradient_and_hessian) {
      // Node blocks b ≥ a were computed (all i, k): mirror them, so that H is
      // symmetric to the last bit (C_ijkl = C_klij for hyperelastic W).
      for (int a = 0; a < NN; ++a)
        for (int b = a + 1; b < NN; ++b)
          for (int i = 0; i < D; ++i)
            for (int k = 0; k < D; ++k) K[b * D + k][a * D + i] = K[a * D + i][b * D + k];
      for (int a = 0; a < NN; ++a)  // and within the diagonal blocks
        for (int i = 0; i < D; ++i)
          for (int k = i + 1; k < D; ++k) K[a * D + k][a * D + i] = K[a * D + i][a * D + k];
      scatter<NN, D>(dofs, nodes, K, *hessian);
    }
  }
  if (eval) {
    eval->energy = energy;
    eval->inverted_cell = inverted;
    eval->min_det = min_det;
  }
}

// σ = J⁻¹ P Fᵀ, averaged over the cell's quadrature points (weighted).
template <int D, int NN>
std::vector<Stress> cauchy_kernel(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                  const solver::Vector& u) {
  const auto ref = reference_gradients<D, NN>(mesh.cell_type);
  MaterialCache<HyperelasticMaterial> material(mesh, materials);
  const DofMap dofs(mesh.n_nodes(), D);
  std::vector<Stress> out(mesh.n_cells());
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int* nodes = mesh.cells.data() + static_cast<size_t>(c) * NN;
    const HyperelasticMaterial& m = material(mesh.cell_material[c]);
    double x[NN][D], g[NN][D];
    load_coordinates<D, NN>(mesh, nodes, x);
    Tensor sigma = Tensor::Zero();
    double volume = 0.0;
    for (int q = 0; q < ref.n_q; ++q) {
      const double w = physical_gradients(ref, q, x, g);
      if (!(w > 0.0) || !std::isfinite(w)) throw degenerate(mesh, c);
      const Tensor H = displacement_gradient<D, NN>(u, dofs, nodes, g);
      const Tensor F = Tensor::Identity() + H;
      const double J = F.determinant();
      if (!(J > 0.0))
        throw std::domain_error(mesh_label(mesh) + ": cell " + std::to_string(c) +
                                " is inverted at this state (det F = " + std::to_string(J) +
                                "): no Cauchy stress there");
      const Tensor P = std::visit([&](const auto& mat) { return Tensor(mat.first_derivative(H)); }, m);
      sigma += w * (P * F.transpose()) / J;
      volume += w;
    }
    sigma /= volume;
    out[c] = {sigma(0, 0),
              sigma(1, 1),
              sigma(2, 2),
              0.5 * (sigma(1, 2) + sigma(2, 1)),
              0.5 * (sigma(0, 2) + sigma(2, 0)),
              0.5 * (sigma(0, 1) + sigma(1, 0))};
  }
  return out;
}

void check_inputs(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                  const solver::Vector& u) {
  const long n = static_cast<long>(mesh.n_nodes()) * mesh.dim;
  if (u.size() != n)
    throw std::invalid_argument("hyperelastic energy: the state has " + std::to_string(u.size()) +
                                " entries, the mesh " + std::to_string(n) + " dofs");
  for (const auto& [id, m] : materials) std::visit([&](const auto& mat) { mat.validate(material_name(mesh, id)); }, m);
}

void run(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials, const solver::Vector& u,
         Want want, HyperelasticEvaluation* eval, solver::Vector* gradient, solver::Matrix* hessian) {
  check_inputs(mesh, materials, u);
  switch (mesh.cell_type) {
    case grid::CellType::tri3:
      return hyperelastic_kernel<2, 3>(mesh, materials, u, want, eval, gradient, hessian);
    case grid::CellType::quad4:
      return hyperelastic_kernel<2, 4>(mesh, materials, u, want, eval, gradient, hessian);
    case grid::CellType::tet4:
      return hyperelastic_kernel<3, 4>(mesh, materials, u, want, eval, gradient, hessian);
    case grid::CellType::hex8:
      return hyperelastic_kernel<3, 8>(mesh, materials, u, want, eval, gradient, hessian);
  }
}

}  // namespace

HyperelasticEvaluation hyperelastic_energy(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                           const solver::Vector& u) {
  HyperelasticEvaluation e;
  run(mesh, materials, u, Want::energy, &e, nullptr, nullptr);
  return e;
}

void add_hyperelastic_gradient(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                               const solver::Vector& u, solver::Vector& gradient) {
  if (gradient.size() != u.size()) gradient = solver::Vector::Zero(u.size());
  run(mesh, materials, u, Want::gradient, nullptr, &gradient, nullptr);
}

void add_hyperelastic_gradient_and_hessian(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                           const solver::Vector& u, solver::Vector& g, solver::Matrix& H) {
  if (g.size() != u.size()) g = solver::Vector::Zero(u.size());
  check_square(mesh, mesh.dim, H);
  run(mesh, materials, u, Want::gradient_and_hessian, nullptr, &g, &H);
}

void add_hyperelastic_hessian(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                              const solver::Vector& u, solver::Matrix& H) {
  check_square(mesh, mesh.dim, H);
  run(mesh, materials, u, Want::hessian, nullptr, nullptr, &H);
}

std::vector<Stress> cauchy_stress(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                  const solver::Vector& u) {
  check_inputs(mesh, materials, u);
  switch (mesh.cell_type) {
    case grid::CellType::tri3:
      return cauchy_kernel<2, 3>(mesh, materials, u);
    case grid::CellType::quad4:
      return cauchy_kernel<2, 4>(mesh, materials, u);
    case grid::CellType::tet4:
      return cauchy_kernel<3, 4>(mesh, materials, u);
    case grid::CellType::hex8:
      return cauchy_kernel<3, 8>(mesh, materials, u);
  }
  return {};
}

}  // namespace cmg::contact
