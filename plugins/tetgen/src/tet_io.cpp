// Tet mesh files, chosen by extension, each written through AtomicFile: VTK XML unstructured grid
// (.vtu, ascii), Gmsh 4.1 ascii (.msh), Medit (.mesh), TetGen (.node + .ele). Coordinates are
// printed with 17 significant digits, so a reader gets back the doubles written.

#include <adf/tetgen/tetmesh.h>

#include <adf/core/error.h>
#include <adf/io/atomic_file.h>
#include <adf/io/file_extension.h>

#include <glm/common.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace adf::tet {

namespace {

/// A FILE* on an AtomicFile's temporary path; close() checks every write reached the disk.
class Output {
public:
    explicit Output(AtomicFile& file)
        : mFile(file), mOut(std::fopen(file.tempPath().c_str(), "wb")) {
        if (!mOut) throw IoError("cannot write " + file.path());
    }
    ~Output() {
        if (mOut) std::fclose(mOut);
    }
    Output(const Output&) = delete;
    Output& operator=(const Output&) = delete;
    [[nodiscard]] std::FILE* get() const { return mOut; }
    void close() {
        const bool bad = std::ferror(mOut) != 0;
        const int rc = std::fclose(mOut);
        mOut = nullptr;
        if (bad || rc != 0) throw IoError("cannot write " + mFile.path() + " (disk full?)");
    }

private:
    AtomicFile& mFile;
    std::FILE* mOut;
};

void writePoint(std::FILE* f, const Vec3& p, const char* end) {
    std::fprintf(f, "%.17g %.17g %.17g%s", p.x, p.y, p.z, end);
}

void writeVtu(const TetMesh& m, std::FILE* f) {
    std::fprintf(f,
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "<UnstructuredGrid>\n<Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n"
                 "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
                 "format=\"ascii\">\n",
                 m.points.size(), m.tets.size());
    for (const Vec3& p : m.points) writePoint(f, p, "\n");
    std::fputs("</DataArray>\n</Points>\n<Cells>\n"
               "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
               f);
    for (const auto& t : m.tets) std::fprintf(f, "%u %u %u %u\n", t[0], t[1], t[2], t[3]);
    std::fputs("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n", f);
    for (std::size_t i = 0; i < m.tets.size(); ++i) std::fprintf(f, "%zu\n", 4 * (i + 1));
    std::fputs("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n", f);
    for (std::size_t i = 0; i < m.tets.size(); ++i) std::fputs("10\n", f); // VTK_TETRA
    std::fputs("</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n", f);
}

void writeMsh(const TetMesh& m, std::FILE* f) {
    // One volume entity (tag 1) holding every node and every 4-node tetrahedron (type 4).
    Vec3 lo(0.0), hi(0.0);
    if (!m.points.empty()) {
        lo = hi = m.points[0];
        for (const Vec3& p : m.points) lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
    std::fprintf(f, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 1\n");
    std::fprintf(f, "1 %.17g %.17g %.17g %.17g %.17g %.17g 0 0\n$EndEntities\n", lo.x, lo.y, lo.z,
                 hi.x, hi.y, hi.z);
    const std::size_t n = m.points.size(), e = m.tets.size();
    std::fprintf(f, "$Nodes\n1 %zu 1 %zu\n3 1 0 %zu\n", n, n, n);
    for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%zu\n", i + 1);
    for (const Vec3& p : m.points) writePoint(f, p, "\n");
    std::fprintf(f, "$EndNodes\n$Elements\n1 %zu 1 %zu\n3 1 4 %zu\n", e, e, e);
    for (std::size_t i = 0; i < e; ++i) {
        const auto& t = m.tets[i];
        std::fprintf(f, "%zu %u %u %u %u\n", i + 1, t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1);
    }
    std::fputs("$EndElements\n", f);
}

void writeMedit(const TetMesh& m, std::FILE* f) {
    std::fprintf(f, "MeshVersionFormatted 2\nDimension 3\nVertices\n%zu\n", m.points.size());
    for (const Vec3& p : m.points) writePoint(f, p, " 0\n");
    std::fprintf(f, "Tetrahedra\n%zu\n", m.tets.size());
    for (const auto& t : m.tets)
        std::fprintf(f, "%u %u %u %u 0\n", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1);
    std::fputs("End\n", f);
}

void writeNode(const TetMesh& m, std::FILE* f) {
    std::fprintf(f, "%zu 3 0 0\n", m.points.size());
    for (std::size_t i = 0; i < m.points.size(); ++i) {
        std::fprintf(f, "%zu ", i);
        writePoint(f, m.points[i], "\n");
    }
}

void writeEle(const TetMesh& m, std::FILE* f) {
    std::fprintf(f, "%zu 4 0\n", m.tets.size());
    for (std::size_t i = 0; i < m.tets.size(); ++i) {
        const auto& t = m.tets[i];
        std::fprintf(f, "%zu %u %u %u %u\n", i, t[0], t[1], t[2], t[3]);
    }
}

} // namespace

bool isTetMeshPath(const std::string& path) {
    const std::string e = lowerExtension(path);
    return e == ".vtu" || e == ".msh" || e == ".mesh" || e == ".node";
}

void writeTetMesh(const TetMesh& mesh, const std::string& path) {
    const std::string e = lowerExtension(path);
    if (!isTetMeshPath(path))
        throw InputError("unknown tet mesh format '" + e + "' of " + path +
                         " (use .vtu, .msh, .mesh or .node)");
    using Writer = void (*)(const TetMesh&, std::FILE*);
    std::vector<std::pair<std::string, Writer>> files;
    if (e == ".vtu") files = {{path, writeVtu}};
    if (e == ".msh") files = {{path, writeMsh}};
    if (e == ".mesh") files = {{path, writeMedit}};
    if (e == ".node")
        files = {{path, writeNode},
                 {std::filesystem::path(path).replace_extension(".ele").string(), writeEle}};
    // Write every file first, then rename them all: a failure leaves none of them behind.
    std::vector<std::unique_ptr<AtomicFile>> atomic;
    for (const auto& [name, writer] : files) {
        atomic.push_back(std::make_unique<AtomicFile>(name));
        Output out(*atomic.back());
        writer(mesh, out.get());
        out.close();
    }
    for (auto& a : atomic) a->commit();
}

} // namespace adf::tet
