#include "solver/block_structure.hh"

#include <cassert>
#include <stdexcept>
#include <string>

namespace cmg::solver {

namespace {

// Builds a compressed CSR matrix from row sizes that the caller then fills:
// avoids triplets (and their sort) for structure-preserving copies.
Matrix allocate_csr(int rows, int cols, const std::vector<int>& row_nnz) {
  Matrix M(rows, cols);
  long total = 0;
  for (int n : row_nnz) total += n;
  M.resizeNonZeros(total);
  int* outer = M.outerIndexPtr();
  outer[0] = 0;
  for (int i = 0; i < rows; ++i) outer[i + 1] = outer[i] + row_nnz[i];
  return M;
}

}  // namespace

Matrix expand_blocks(const Matrix& P_nodes_in, int d) {
  if (d < 1) throw std::invalid_argument("expand_blocks: block size must be >= 1, got " + std::to_string(d));
  if (d == 1 || !P_nodes_in.isCompressed()) {
    Matrix P_nodes = P_nodes_in;
    P_nodes.makeCompressed();
    return d == 1 ? P_nodes : expand_blocks(P_nodes, d);
  }
  const Matrix& P_nodes = P_nodes_in;  // compressed: read in place
  const int nr = static_cast<int>(P_nodes.rows()), nc = static_cast<int>(P_nodes.cols());
  const int* po = P_nodes.outerIndexPtr();
  const int* pi = P_nodes.innerIndexPtr();
  const double* pv = P_nodes.valuePtr();
  std::vector<int> row_nnz(static_cast<size_t>(nr) * d);
  for (int i = 0; i < nr; ++i)
    for (int a = 0; a < d; ++a) row_nnz[static_cast<size_t>(d) * i + a] = po[i + 1] - po[i];
  Matrix P = allocate_csr(nr * d, nc * d, row_nnz);
  int* inner = P.innerIndexPtr();
  double* val = P.valuePtr();
  long pos = 0;
  for (int i = 0; i < nr; ++i)
    for (int a = 0; a < d; ++a)
      for (int k = po[i]; k < po[i + 1]; ++k, ++pos) {
        inner[pos] = d * pi[k] + a;  // sorted because pi is sorted within the row
        val[pos] = pv[k];
      }
  return P;
}

Matrix truncate_rows(const Matrix& P_in, const DofMask& mask) {
  if (static_cast<long>(mask.size()) != P_in.rows())
    throw std::invalid_argument("truncate_rows: mask has " + std::to_string(mask.size()) + " entries, matrix has " +
                                std::to_string(P_in.rows()) + " rows");
  Matrix P = P_in;
  P.makeCompressed();
  const int nr = static_cast<int>(P.rows());
  const int* po = P.outerIndexPtr();
  std::vector<int> row_nnz(nr);
  for (int i = 0; i < nr; ++i) row_nnz[i] = mask[i] ? 0 : po[i + 1] - po[i];
  Matrix T = allocate_csr(nr, static_cast<int>(P.cols()), row_nnz);
  long pos = 0;
  for (int i = 0; i < nr; ++i) {
    if (mask[i]) continue;
    for (int k = po[i]; k < po[i + 1]; ++k, ++pos) {
      T.innerIndexPtr()[pos] = P.innerIndexPtr()[k];
      T.valuePtr()[pos] = P.valuePtr()[k];
    }
  }
  return T;
}

Matrix identity_rows_cols(const Matrix& A_in, const DofMask& mask) {
  if (A_in.rows() != A_in.cols() || static_cast<long>(mask.size()) != A_in.rows())
    throw std::invalid_argument("identity_rows_cols: need a square matrix and one flag per row");
  Matrix A = A_in;
  A.makeCompressed();
  const int n = static_cast<int>(A.rows());
  const int* ao = A.outerIndexPtr();
  const int* ai = A.innerIndexPtr();
  std::vector<int> row_nnz(n);
  for (int i = 0; i < n; ++i) {
    if (mask[i]) {
      row_nnz[i] = 1;
      continue;
    }
    int cnt = 0;
    for (int k = ao[i]; k < ao[i + 1]; ++k)
      if (!mask[ai[k]]) ++cnt;
    row_nnz[i] = cnt;
  }
  Matrix T = allocate_csr(n, n, row_nnz);
  long pos = 0;
  for (int i = 0; i < n; ++i) {
    if (mask[i]) {
      T.innerIndexPtr()[pos] = i;
      T.valuePtr()[pos++] = 1.0;
      continue;
    }
    for (int k = ao[i]; k < ao[i + 1]; ++k)
      if (!mask[ai[k]]) {
        T.innerIndexPtr()[pos] = ai[k];
        T.valuePtr()[pos++] = A.valuePtr()[k];
      }
  }
  assert(pos == T.nonZeros());
  return T;
}

}  // namespace cmg::solver
