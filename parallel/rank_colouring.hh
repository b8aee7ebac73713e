// The order in which the parallel Gauß–Seidel sweeps visit a rank's node
// blocks so that a sweep on any partition is an exact (block) Gauß–Seidel
// sweep in one global order — hence an energy descent and as strong a
// smoother as the serial one — rather than Jacobi across ranks.
//
// The ranks are coloured so that no two neighbours (ranks sharing a matrix
// entry) have the same colour (greedy in rank order over the gathered rank
// graph; a few colours for the partitions of a mesh). A rank's blocks are
// interior (no off-rank column) or interface. The forward sweep's global
// order is: every rank's interior blocks, then the interface blocks of
// colour 0, of colour 1, …; ghost values are brought before each colour's
// turn. Then an interior block sees only its own rank's values (interface
// ones not yet swept: correct for this order), and an interface block of
// colour c sees the new values of neighbours of colour < c (swept and
// brought) and the old ones of colour > c (not yet swept) — exactly
// Gauß–Seidel. The backward sweep is the reverse order. Communication: one
// ghost update per colour and sweep instead of one per sweep; the interface
// blocks of colour c wait for those of colour < c (a small share of the
// work: the interface rows).
//
// The ℓ1 alternative (RankCoupling::l1: Jacobi across ranks made a descent by
// adding Σ_{off-rank j} |a_ij| to the diagonal; Baker, Falgout, Kolev & Yang,
// SISC 33 (2011)) needs one ghost update per sweep but weakens the interface
// rows: on the shipped examples with a W/V(2,2) CG it took 13–26 iterations
// on 2 ranks where the serial sweep takes 10–16 (run_against_serial.py).
#pragma once

#include <vector>

#include "parallel/local_rows.hh"
#include "parallel/petsc_handle.hh"

namespace cmg::parallel {

/// How a parallel sweep treats the couplings to other ranks' dofs.
enum class RankCoupling {
  coloured,  ///< exact Gauß–Seidel in the rank-coloured order (RankColouredOrder; the default)
  l1,        ///< Jacobi across ranks, the ℓ1 diagonal majorant (one ghost update per sweep)
  hybrid     ///< Jacobi across ranks, plain diagonal: not a descent in general (comparison only)
};

class RankColouredOrder {
 public:
  /// A: MATMPIAIJ with a symmetric pattern, node-major rows in blocks of
  /// block_size. Collective (gathers the rank graph).
  RankColouredOrder(Mat A, int block_size);

  int colour() const { return colour_; }
  int n_colours() const { return n_colours_; }
  /// Block indices (node numbers on this rank), ascending.
  const std::vector<int>& interior() const { return interior_; }
  const std::vector<int>& interface() const { return interface_; }

  /// One sweep of x in this order: sweep_blocks(blocks, ghosts) on the
  /// interior blocks (ghosts nullptr), and for each colour, after a ghost
  /// update of x through `rows`, on this rank's interface blocks in its
  /// colour's turn; backward: the reverse. The smoothers' one driver of the
  /// order. Collective (the ghost updates).
  template <class SweepBlocks>
  void sweep(LocalRows& rows, Vec x, bool forward, SweepBlocks&& sweep_blocks) const {
    const bool communicate = n_colours_ > 1 || !interface_.empty();
    if (forward) sweep_blocks(interior_, nullptr);
    for (int step = 0; step < n_colours_ && communicate; ++step) {
      const int c = forward ? step : n_colours_ - 1 - step;
      const double* ghosts = rows.ghosts(x);
      if (c == colour_) sweep_blocks(interface_, ghosts);
    }
    if (!forward) sweep_blocks(interior_, nullptr);
  }

 private:
  int colour_ = 0, n_colours_ = 1;
  std::vector<int> interior_, interface_;
};

}  // namespace cmg::parallel
