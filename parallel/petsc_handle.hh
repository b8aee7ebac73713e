// PETSc objects as C++ values: a handle that destroys its object, and the
// check that turns a PETSc error code into an exception naming the call.
#pragma once

#include <petscdm.h>
#include <petscksp.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace cmg::parallel {

inline void check_petsc(PetscErrorCode ierr, const char* what) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw std::runtime_error(std::string("PETSc: ") + what + " failed: " + (text ? text : "unknown error"));
}
#define CMG_PETSC_CALL(call) ::cmg::parallel::check_petsc((call), #call)

/// MPI and PETSc for a parallel program (PetscInitialize; PetscFinalize at
/// the end of main). PETSc's own signal handler stays off, so that a crash or
/// a kill keeps the default behaviour and mpiexec reports it. The command
/// line is the program's (CLI11), not PETSc's: PETSc options come from
/// PETSC_OPTIONS. Returns false if the initialisation failed.
inline bool initialize_petsc(char* program) {
  static char no_signal_handler[] = "-no_signal_handler";
  char* args[] = {program, no_signal_handler, nullptr};
  int argc = 2;
  char** argv = args;
  return PetscInitialize(&argc, &argv, nullptr, nullptr) == 0;
}

inline PetscErrorCode destroy(Mat* m) { return MatDestroy(m); }
inline PetscErrorCode destroy(Vec* v) { return VecDestroy(v); }
inline PetscErrorCode destroy(KSP* k) { return KSPDestroy(k); }
inline PetscErrorCode destroy(IS* i) { return ISDestroy(i); }
inline PetscErrorCode destroy(VecScatter* s) { return VecScatterDestroy(s); }
inline PetscErrorCode destroy(DM* d) { return DMDestroy(d); }

/// Owns one PETSc object (Mat, Vec, KSP, IS, VecScatter, DM); movable, not copyable.
template <class T>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T object) : object_(object) {}
  Handle(Handle&& other) noexcept : object_(std::exchange(other.object_, nullptr)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      object_ = std::exchange(other.object_, nullptr);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  void reset() {
    if (object_) destroy(&object_);
    object_ = nullptr;
  }
  T get() const { return object_; }
  T* out() {  // for PETSc's creation calls
    reset();
    return &object_;
  }
  operator T() const { return object_; }

 private:
  T object_ = nullptr;
};

}  // namespace cmg::parallel
