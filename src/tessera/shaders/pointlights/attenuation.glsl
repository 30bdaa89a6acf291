// Distance falloff of point and spot lights: I / (1 + d^2), so it stays finite at the bulb,
// times a window (1 - (d / range)^4)^2 that takes it smoothly to exactly 0 at `range` (no
// visible edge where a light's influence ends). tessera.passes.pointlights.attenuation is the
// same formula in Python for the analytic tests.
float distance_attenuation(float dist, float range) {
    float x = dist / max(range, 1e-6);
    float window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
    return window * window / (1.0 + dist * dist);
}
