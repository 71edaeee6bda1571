// The table of adf subcommands. A new subcommand: write cmd_<name>.cpp defining
// `int run<Name>(const std::vector<std::string>&)`, declare it here and add one row.

#include "cli.h"

namespace adf::cli {

int runBuild(const std::vector<std::string>& args);
int runInfo(const std::vector<std::string>& args);
int runMesh(const std::vector<std::string>& args);
#ifdef ADF_HAVE_RENDER
int runRender(const std::vector<std::string>& args);
#endif
#ifdef ADF_HAVE_OPENVDB
int runConvert(const std::vector<std::string>& args);
int runExport(const std::vector<std::string>& args);
int runCheck(const std::vector<std::string>& args);
#endif
#ifdef ADF_HAVE_TETGEN
int runTetmesh(const std::vector<std::string>& args);
#endif

const std::vector<Command>& commands() {
    static const std::vector<Command> table = {
        {"build", "build an ADF of an analytic shape (sphere, box, torus, plate, capsule)",
         runBuild},
        {"info", "print what an .adf file holds: cells per level, bytes, bound, timings", runInfo},
        {"mesh", "extract an ADF's iso-surface as a closed triangle mesh: .obj .ply .stl .off",
         runMesh},
#ifdef ADF_HAVE_RENDER // cmd_render.cpp (src/render)
        {"render", "ray-cast an ADF into a PNG or EXR image (OpenGL or CPU)", runRender},
#endif
#ifdef ADF_HAVE_OPENVDB // cmd_convert.cpp, cmd_export.cpp, cmd_check.cpp (plugins/openvdb)
        {"convert", "convert a VDB or NanoVDB level set or a closed mesh into an ADF", runConvert},
        {"export", "sample an ADF back into a narrow-band level set: .vdb or NanoVDB .nvdb",
         runExport},
        {"check", "re-measure an ADF against its source; exit 4 if the bound breaks", runCheck},
#endif
#ifdef ADF_HAVE_TETGEN // cmd_tetmesh.cpp (plugins/tetgen)
        {"tetmesh", "mesh an ADF's interior with tetrahedra (TetGen): .vtu .msh .mesh .node",
         runTetmesh},
#endif
    };
    return table;
}

} // namespace adf::cli
