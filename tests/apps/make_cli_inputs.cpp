// Writes the .vdb inputs of the CLI tests into the folder given as argv[1]: sphere.vdb (level set
// 'sphere', r 10, voxel 0.5), sphere9.vdb (the same name, r 9: a wrong source for `adf check`),
// two.vdb (level sets 'a' and 'b'), fog.vdb (a fog volume 'density'), a sequence of four
// frames seq/fluid.0001.vdb .. seq/fluid.0004.vdb (level set 'fluid', radius 6 + frame), and
// blobs15.vdb (level set 'blobs': a sphere of radius 10 voxels and a cube of 20, 24000 voxels
// apart along x, 18000 along y and 12000 along z, voxel 0.05: a domain of 2^15 voxels).

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetPlatonic.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <filesystem>
#include <iostream>
#include <string>

namespace {

openvdb::FloatGrid::Ptr sphere(float radius, const std::string& name) {
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.f),
                                                                      0.5f, 3.f);
    g->setName(name);
    return g;
}

void write(const std::string& path, const openvdb::GridPtrVec& grids) {
    openvdb::io::File f(path);
    f.write(grids);
    f.close();
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: make_cli_inputs FOLDER\n";
        return 1;
    }
    openvdb::initialize();
    const std::string dir = argv[1];
    write(dir + "/sphere.vdb", {sphere(10.f, "sphere")});
    write(dir + "/sphere9.vdb", {sphere(9.f, "sphere")});
    write(dir + "/two.vdb", {sphere(10.f, "a"), sphere(8.f, "b")});
    auto fog = sphere(6.f, "density");
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    write(dir + "/fog.vdb", {fog});
    std::filesystem::create_directories(dir + "/seq");
    for (int frame = 1; frame <= 4; ++frame)
        write(dir + "/seq/fluid.000" + std::to_string(frame) + ".vdb",
              {sphere(6.f + float(frame), "fluid")});
    const float vs = 0.05f;
    auto blobs = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        10.f * vs, openvdb::Vec3f(12000.f, 9000.f, -6000.f) * vs, vs, 3.f);
    blobs->tree().merge(openvdb::tools::createLevelSetCube<openvdb::FloatGrid>(
                            20.f * vs, openvdb::Vec3f(-12000.f, -9000.f, 6000.f) * vs, vs, 3.f)
                            ->tree());
    blobs->setName("blobs");
    write(dir + "/blobs15.vdb", {blobs});
    return 0;
}
