#include "orbit_camera.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace adf::view {

OrbitCamera::OrbitCamera(const render::Camera& camera) : mCamera(camera) {
    const Vec3 d = camera.eye - camera.target;
    mDistance = glm::length(d);
    const Vec3 n = d / mDistance;
    mPitch = std::asin(std::clamp(n.y, -1.0, 1.0));
    mYaw = std::atan2(n.x, n.z);
}

void OrbitCamera::update() {
    const double limit = 89.5 * M_PI / 180.0;
    mPitch = std::clamp(mPitch, -limit, limit);
    const Vec3 d(std::cos(mPitch) * std::sin(mYaw), std::sin(mPitch),
                 std::cos(mPitch) * std::cos(mYaw));
    mCamera.eye = mCamera.target + mDistance * d;
    mCamera.up = Vec3(0.0, 1.0, 0.0);
}

void OrbitCamera::orbit(double dx, double dy) {
    mYaw -= dx * 0.008;
    mPitch += dy * 0.008;
    update();
}

void OrbitCamera::pan(double dx, double dy, int height) {
    const Vec3 forward = glm::normalize(mCamera.target - mCamera.eye);
    const Vec3 right = glm::normalize(glm::cross(forward, mCamera.up));
    const Vec3 up = glm::cross(right, forward);
    const double scale =
        2.0 * mDistance * std::tan(0.5 * mCamera.fovYDegrees * M_PI / 180.0) / std::max(1, height);
    mCamera.target += (-dx * right + dy * up) * scale;
    update();
}

void OrbitCamera::zoom(double steps) {
    mDistance *= std::pow(0.9, steps);
    update();
}

} // namespace adf::view
