#pragma once
// Contact parameters of a scenario: the scenario's `contact:` block. Off by
// default, and off is exactly the simulator without contact (test Contact.Off...).
namespace vine::sim {

struct ContactOptions {
  bool enabled = false;
  // Normal penalty k [N/m] per sample sphere: a sample pressed with force F sinks F / k into
  // the obstacle. 5000 N/m keeps the tube's whole weight (about 0.1 N) under 0.02 mm deep.
  double stiffness_n_per_m = 5000.0;
  double friction = 0.3;             // Coulomb coefficient mu (0: frictionless)
  // Regularised Coulomb friction: a sticking sample may creep this far [m] before friction
  // saturates at mu N (the spring mu N / slip_m holds it below that).
  double slip_m = 2e-4;
  double tunnel_wall_m = 0.003;      // wall thickness of scene.tunnels; the wall starts at radius_m
  int samples_per_segment = 2;       // contact spheres per backbone segment (its end and between)

  /// Throws vine::InvalidInput naming the key ("contact.friction: must be finite and >= 0").
  void validate() const;
};

}  // namespace vine::sim
