// Predicts the LFO frequency with both models of libmodel from measured two-phase inputs.
//   omega0_models RHO_G M_S H_G   (number units: per d³, per d², d)
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "lfo/model/models.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: omega0_models RHO_G M_S H_G\n");
    return 2;
  }
  try {
    const double rho_g = std::atof(argv[1]), m_s = std::atof(argv[2]), h_g = std::atof(argv[3]);
    std::printf("omega0_continuum = %.6g rad/t_g\n", lfo::model::omega0_continuum(rho_g, m_s));
    std::printf("omega0_thermodynamic = %.6g rad/t_g\n", lfo::model::omega0_thermodynamic(h_g));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omega0_models: %s\n", e.what());
    return 2;
  }
  return 0;
}
