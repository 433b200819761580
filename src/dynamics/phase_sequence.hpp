#pragma once
// The phase vocabulary of the paper: a jump is a sequence of flight phases, touchdowns
// (the inelastic impact of a named point, an instant: eq. modelingDiscontinuity) and
// single-contact phases of that point. One spelling and one validator for every user of a
// sequence: the simulator (`simulate --phases`) and the experiment runner.
#include <string>
#include <vector>

namespace longjump {

class Model;

enum class PhaseKind { Flight, Touchdown, Contact };

/// "flight", "touchdown", "contact" (the kind keys of experiment files).
std::string toString(PhaseKind kind);

struct PhaseSpec {
  PhaseKind kind = PhaseKind::Flight;
  std::string point;          ///< contact point of touchdown/contact phases, "" in flight
  std::string label() const;  ///< "flight", "touchdown:toe_r", "contact:toe_r"
};

/// Parses "flight,touchdown:toe_r,contact:toe_r,flight" (items as label() writes them),
/// checks that every point exists in the model, then checkPhaseSequence. Errors are
/// InputError(source, field, ...) naming the item.
std::vector<PhaseSpec> parsePhaseSequence(const std::string& text, const Model& model,
                                          const std::string& source = "",
                                          const std::string& field = "--phases");

/// Throws InputError(source, field, ...) unless the sequence is non-empty, every touchdown
/// is followed by a contact of the same point, and every contact starts the sequence or
/// follows a touchdown of its point.
void checkPhaseSequence(const std::vector<PhaseSpec>& phases, const std::string& source = "",
                        const std::string& field = "--phases");

}  // namespace longjump
