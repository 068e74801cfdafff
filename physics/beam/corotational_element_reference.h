// The corotational element evaluated by automatic differentiation (jet.h): its strain energy as a
// second-order Jet over the nine variables it depends on. This is the element's first
// implementation, kept as the oracle the fast analytic one (corotational_element.cpp) is tested
// against: it is short, follows formulation.md §1 line by line and has no hand-derived
// derivative in it. About 50 times slower than evaluateCorotationalElement; not for production.
#pragma once

#include "beam/corotational_element.h"

namespace pipelay {

// Same contract, inputs and outputs as evaluateCorotationalElement.
CorotationalResponse evaluateCorotationalElementReference(const ElementNodes& nodes,
                                                          double restLength,
                                                          const BeamStiffness& stiffness,
                                                          bool wantTangent);

}  // namespace pipelay
