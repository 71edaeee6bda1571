// Validation of VDB level sets: what every grid passes before it is used (class, value type,
// transform, emptiness, finite values, background), with one message naming the grid and problem.

#include "detail.h"

#include <adf/core/error.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace adf::vdb::detail {

namespace {

constexpr double kMinVoxel = 1e-5;
constexpr double kMaxVoxel = 1e5;

/// The checks every level set passes before it is used (the grid is float by now).
void validateLevelSet(const openvdb::FloatGrid& grid, const std::string& label) {
    if (grid.getGridClass() != openvdb::GRID_LEVEL_SET) {
        const std::string cls =
            grid.getGridClass() == openvdb::GRID_FOG_VOLUME
                ? std::string("a fog volume")
                : "of class '" + openvdb::GridBase::gridClassToString(grid.getGridClass()) + "'";
        throw InputError("importLevelSet: " + label + " is " + cls + "; expected a level set");
    }
    checkTransform(grid.transform(), label);
    if (grid.tree().activeVoxelCount() == 0)
        throw InputError("importLevelSet: " + label + " is empty (no active voxels)");
    const float bg = grid.background();
    if (!std::isfinite(bg) || !(bg > 0.f)) {
        std::ostringstream s;
        s << "importLevelSet: " << label << " has background " << bg
          << "; expected a positive finite half width";
        throw InputError(s.str());
    }
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) {
        if (!std::isfinite(*it)) {
            std::ostringstream s;
            s << "importLevelSet: " << label << " holds a non-finite value (" << *it
              << ") at voxel " << it.getCoord();
            throw InputError(s.str());
        }
    }
}

} // namespace

std::string inQuotes(const std::string& s) {
    return "'" + s + "'";
}

std::string gridLabel(const std::string& name, const std::string& where) {
    return "grid " + inQuotes(name) + " in " + (where.empty() ? std::string("memory") : where);
}

/// Voxel size of a transform that is linear, uniform, unrotated and unmirrored; throws otherwise.
double checkTransform(const openvdb::math::Transform& xform, const std::string& label) {
    if (!xform.isLinear())
        throw InputError("importLevelSet: " + label + " has a non-linear (" + xform.mapType() +
                         ") transform; expected a linear transform with uniform voxels");
    if (!xform.hasUniformScale()) {
        const openvdb::Vec3d v = xform.voxelSize();
        std::ostringstream s;
        s << "importLevelSet: " << label << " has non-uniform voxels (" << v[0] << " x " << v[1]
          << " x " << v[2] << "); expected cubic voxels";
        throw InputError(s.str());
    }
    const openvdb::Mat4d m = xform.baseMap()->getAffineMap()->getMat4();
    const double vs = xform.voxelSize()[0];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            const double want = r == c ? vs : 0.0;
            if (std::abs(m(r, c) - want) > 1e-9 * std::abs(vs))
                throw InputError("importLevelSet: " + label +
                                 " has a rotated or mirrored transform; expected voxels aligned "
                                 "with the world axes");
        }
    if (!(vs >= kMinVoxel && vs <= kMaxVoxel)) {
        std::ostringstream s;
        s << "importLevelSet: " << label << " has voxel size " << vs
          << "; expected one in [1e-5, 1e5] world units";
        throw InputError(s.str());
    }
    return vs;
}

void requireFloatOrDouble(const openvdb::GridBase& grid, const std::string& where) {
    if (!grid.isType<openvdb::FloatGrid>() && !grid.isType<openvdb::DoubleGrid>())
        throw InputError("importLevelSet: " + gridLabel(grid.getName(), where) + " holds " +
                         grid.valueType() + " values; expected a float or double level set");
}

/// Converts a grid of any type to a validated float level set, or says why it cannot.
openvdb::FloatGrid::Ptr asFloatLevelSet(const openvdb::GridBase::ConstPtr& base,
                                        const std::string& where) {
    if (!base) throw InputError("importLevelSet: null grid");
    const std::string label = gridLabel(base->getName(), where);
    openvdb::FloatGrid::Ptr grid;
    if (auto f = openvdb::GridBase::constGrid<openvdb::FloatGrid>(base)) {
        grid = f->deepCopy();
    } else if (auto d = openvdb::GridBase::constGrid<openvdb::DoubleGrid>(base)) {
        const double bg = d->background();
        if (!std::isfinite(bg) || std::abs(bg) > double(std::numeric_limits<float>::max()))
            throw InputError("importLevelSet: " + label + " has a background beyond float range");
        // Tree's converting copy: every value and tile becomes float (out-of-range values become
        // infinite and are rejected by validateLevelSet below).
        auto tree = std::make_shared<openvdb::FloatTree>(d->tree());
        grid = openvdb::FloatGrid::create(tree);
        grid->setTransform(d->transform().copy());
        grid->setName(d->getName());
        grid->setGridClass(d->getGridClass());
    } else {
        requireFloatOrDouble(*base, where);
    }
    validateLevelSet(*grid, label);
    return grid;
}

openvdb::FloatGrid::Ptr asFloatLevelSet(openvdb::GridBase::Ptr&& owned, const std::string& where) {
    if (owned.use_count() == 1) {
        if (openvdb::FloatGrid::Ptr grid = openvdb::GridBase::grid<openvdb::FloatGrid>(owned)) {
            owned.reset(); // the grid's only holder now: nothing else can see it change
            validateLevelSet(*grid, gridLabel(grid->getName(), where));
            return grid;
        }
    }
    return asFloatLevelSet(openvdb::GridBase::ConstPtr(std::move(owned)), where);
}

} // namespace adf::vdb::detail
