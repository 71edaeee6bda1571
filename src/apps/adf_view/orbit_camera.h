#pragma once

#include <adf/trace/camera.h>

namespace adf::view {

/// @brief An orbit / pan / zoom camera around a target, y up. Starts exactly at a preset camera
/// and only departs from it when moved, so an unmoved viewer renders the preset's pixels.
class OrbitCamera {
public:
    /// Start at @p camera (its eye, target and fov).
    explicit OrbitCamera(const render::Camera& camera);

    /// Rotate by @p dx, @p dy pixels of mouse motion.
    void orbit(double dx, double dy);
    /// Move the target in the view plane by @p dx, @p dy pixels of an image @p height pixels high.
    void pan(double dx, double dy, int height);
    /// Move towards the target by @p steps wheel steps (negative: away).
    void zoom(double steps);

    [[nodiscard]] const render::Camera& camera() const { return mCamera; }

private:
    void update();

    render::Camera mCamera;
    double mYaw = 0.0, mPitch = 0.0, mDistance = 1.0; // radians, radians, world units
};

} // namespace adf::view
