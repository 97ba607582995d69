// Typed errors thrown by the core. The Python layer maps each to a subclass of
// remeshbench.RemeshError (InvalidInputError, TopologyError, SolverError), so callers can tell a bad
// input from a topological impossibility from an algorithm that did not converge.
#pragma once
#include <stdexcept>
#include <string>

namespace rb {

// The input violates a documented precondition (shape, index range, non-finite value, empty mesh).
struct InvalidInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// The input's connectivity cannot be represented or kept (non-manifold edge or vertex, ...).
struct TopologyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A run would exceed its output-size cap (RemeshParams::max_vertices); an InvalidInput.
struct OutputSizeError : InvalidInput {
  using InvalidInput::InvalidInput;
};
// A numerical procedure failed (no convergence, NaN produced, scale search failed).
struct SolverError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace rb
