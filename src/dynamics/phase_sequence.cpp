#include "dynamics/phase_sequence.hpp"

#include <sstream>

#include "common/error.hpp"
#include "model/model.hpp"

namespace longjump {

std::string toString(PhaseKind kind) {
  switch (kind) {
    case PhaseKind::Flight:
      return "flight";
    case PhaseKind::Touchdown:
      return "touchdown";
    case PhaseKind::Contact:
      return "contact";
  }
  return "";
}

std::string PhaseSpec::label() const {
  return kind == PhaseKind::Flight ? toString(kind) : toString(kind) + ":" + point;
}

namespace {
PhaseSpec parsePhase(const std::string& item, const Model& model, const std::string& source,
                     const std::string& field) {
  PhaseSpec p;
  const auto colon = item.find(':');
  const std::string kind = item.substr(0, colon);
  if (colon != std::string::npos) p.point = item.substr(colon + 1);
  if (kind == "flight") {
    p.kind = PhaseKind::Flight;
    if (!p.point.empty())
      throw InputError(source, field, "\"" + item + "\": a flight phase takes no point");
  } else if (kind == "touchdown" || kind == "contact") {
    p.kind = kind == "touchdown" ? PhaseKind::Touchdown : PhaseKind::Contact;
    if (p.point.empty())
      throw InputError(source, field, "\"" + item + "\": expected " + kind + ":POINT");
    model.pointIndex(p.point);  // throws with the model's point names
  } else {
    throw InputError(
        source, field,
        "unknown phase \"" + item + "\" (expected flight, touchdown:POINT or contact:POINT)");
  }
  return p;
}
}  // namespace

std::vector<PhaseSpec> parsePhaseSequence(const std::string& text, const Model& model,
                                          const std::string& source, const std::string& field) {
  std::vector<PhaseSpec> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parsePhase(item, model, source, field));
  checkPhaseSequence(out, source, field);
  return out;
}

void checkPhaseSequence(const std::vector<PhaseSpec>& phases, const std::string& source,
                        const std::string& field) {
  if (phases.empty()) throw InputError(source, field, "expected at least one phase");
  for (size_t i = 0; i < phases.size(); ++i) {
    const PhaseSpec& p = phases[i];
    if (p.kind == PhaseKind::Touchdown &&
        (i + 1 >= phases.size() || phases[i + 1].kind != PhaseKind::Contact ||
         phases[i + 1].point != p.point))
      throw InputError(source, field,
                       "touchdown:" + p.point + " must be followed by contact:" + p.point);
    if (p.kind == PhaseKind::Contact && i > 0 &&
        !(phases[i - 1].kind == PhaseKind::Touchdown && phases[i - 1].point == p.point))
      throw InputError(
          source, field,
          "contact:" + p.point + " must start the sequence or follow touchdown:" + p.point);
  }
}

}  // namespace longjump
