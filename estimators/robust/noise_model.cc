#include "estimators/robust/noise_model.h"

namespace noisevo {

const char* KindName(const FittedNoiseModel& model) {
  return std::visit(Overloaded{[](const TopHat&) { return "top_hat"; },
                               [](const TruncatedQuadratic&) { return "truncated_quadratic"; },
                               [](const GaussianUniform&) { return "gaussian_uniform"; },
                               [](const AContrario&) { return "a_contrario"; },
                               [](const PseudoHuber&) { return "pseudo_huber"; },
                               [](const CauchySigma&) { return "cauchy_sigma"; },
                               [](const MagsacPlusPlus&) { return "magsac_plus_plus"; }},
                    model);
}

}  // namespace noisevo
