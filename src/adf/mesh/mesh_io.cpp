// Small readers and writers of triangle meshes: OFF, OBJ, STL (ASCII and binary) and PLY (ASCII
// and binary little-endian). Enough for the closed meshes the converter takes; no materials,
// no textures. Every malformed input throws one message naming the file and where.

#include <adf/core/error.h>
#include <adf/io/adf_file.h>
#include <adf/io/file_extension.h>
#include <adf/mesh/mesh_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <unordered_map>

namespace adf {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string nameOf(const std::string& path) {
    return std::filesystem::path(path).filename().string();
}

std::vector<char> readAll(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("readMesh: cannot open '" + path + "': " +
                      (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("readMesh: cannot open '" + path + "'");
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError("readMesh: error reading '" + path + "'");
    return bytes;
}

[[noreturn]] void bad(const std::string& file, const std::string& where, const std::string& what) {
    throw FormatError("readMesh: " + file + (where.empty() ? "" : " " + where) + ": " + what);
}

/// Adds a polygon as a triangle fan after checking its indices.
void addPolygon(TriangleMesh& mesh, const std::vector<std::int64_t>& poly, const std::string& file,
                const std::string& where) {
    if (poly.size() < 3) bad(file, where, "a face needs at least 3 vertices");
    for (std::int64_t i : poly)
        if (i < 0 || std::uint64_t(i) >= mesh.points.size())
            bad(file, where,
                "vertex index " + std::to_string(i) + " is out of range (the mesh has " +
                    std::to_string(mesh.points.size()) + " vertices)");
    for (std::size_t k = 1; k + 1 < poly.size(); ++k)
        mesh.triangles.push_back(
            {std::uint32_t(poly[0]), std::uint32_t(poly[k]), std::uint32_t(poly[k + 1])});
}

/// @p v rounded to single precision. Through a volatile float: GCC 12 at -O2 drops the round
/// trip double(float(v)) when it vectorises two of them into one store (seen on x and y here).
double single(double v) {
    volatile float f = float(v);
    return double(f);
}

void addPoint(TriangleMesh& mesh, double x, double y, double z, const std::string& file,
              const std::string& where) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || std::abs(x) > 1e30 ||
        std::abs(y) > 1e30 || std::abs(z) > 1e30)
        bad(file, where, "vertex coordinate is not finite");
    // Single precision, as the converter has always read them (and the binary formats hold).
    mesh.points.emplace_back(single(x), single(y), single(z));
}

/// Reads one number token; accepts what strtod accepts (nan, inf, 1e999), so that non-finite
/// coordinates are reported as such rather than as a parse error.
bool readNumber(std::istringstream& in, double& v) {
    std::string tok;
    if (!(in >> tok)) return false;
    char* end = nullptr;
    v = std::strtod(tok.c_str(), &end);
    return end != tok.c_str() && *end == '\0';
}

bool readXyz(std::istringstream& in, double& x, double& y, double& z) {
    return readNumber(in, x) && readNumber(in, y) && readNumber(in, z);
}

/// Line-based tokenizer that skips '#' comments and blank lines.
class Lines {
public:
    explicit Lines(const std::vector<char>& bytes)
        : mText(std::string(bytes.begin(), bytes.end())) {}
    bool next(std::istringstream& line) {
        std::string s;
        while (std::getline(mText, s)) {
            ++mLine;
            const auto hash = s.find('#');
            if (hash != std::string::npos) s.erase(hash);
            if (s.find_first_not_of(" \t\r") == std::string::npos) continue;
            line.clear();
            line.str(s);
            return true;
        }
        return false;
    }
    [[nodiscard]] std::string where() const { return "line " + std::to_string(mLine); }

private:
    std::istringstream mText;
    int mLine = 0;
};

TriangleMesh readOff(const std::vector<char>& bytes, const std::string& file) {
    Lines lines(bytes);
    std::istringstream line;
    if (!lines.next(line)) bad(file, "", "empty file");
    std::string magic;
    line >> magic;
    if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
        bad(file, lines.where(), "expected the OFF header, found '" + magic + "'");
    if (magic.find('4') != std::string::npos || magic.find('n') != std::string::npos)
        bad(file, lines.where(), "only 3D OFF files are supported ('" + magic + "')");
    long long nv = -1, nf = -1;
    if (!(line >> nv)) {
        if (!lines.next(line)) bad(file, "", "missing the vertex and face counts");
        line >> nv;
    }
    if (!(line >> nf) || nv < 0 || nf < 0)
        bad(file, lines.where(), "expected vertex and face counts");
    TriangleMesh mesh;
    // A hostile count must not reserve gigabytes: a vertex takes at least 6 bytes of text.
    mesh.points.reserve(std::min(std::size_t(nv), bytes.size() / 6));
    for (long long i = 0; i < nv; ++i) {
        if (!lines.next(line))
            bad(file, "",
                "truncated: " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
        double x, y, z;
        if (!readXyz(line, x, y, z)) bad(file, lines.where(), "expected 3 vertex coordinates");
        addPoint(mesh, x, y, z, file, lines.where());
    }
    std::vector<std::int64_t> poly;
    for (long long f = 0; f < nf; ++f) {
        if (!lines.next(line))
            bad(file, "",
                "truncated: " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
        long long n = 0;
        if (!(line >> n) || n < 0 || n > 1000000) bad(file, lines.where(), "bad face size");
        poly.resize(std::size_t(n));
        for (auto& v : poly)
            if (!(line >> v))
                bad(file, lines.where(), "expected " + std::to_string(n) + " indices");
        addPolygon(mesh, poly, file, lines.where());
    }
    return mesh;
}

TriangleMesh readObj(const std::vector<char>& bytes, const std::string& file) {
    Lines lines(bytes);
    std::istringstream line;
    TriangleMesh mesh;
    std::vector<std::int64_t> poly;
    while (lines.next(line)) {
        std::string tag;
        line >> tag;
        if (tag == "v") {
            double x, y, z;
            if (!readXyz(line, x, y, z)) bad(file, lines.where(), "expected 3 vertex coordinates");
            addPoint(mesh, x, y, z, file, lines.where());
        } else if (tag == "f") {
            poly.clear();
            std::string item;
            while (line >> item) {
                char* end = nullptr;
                const long long i = std::strtoll(item.c_str(), &end, 10);
                if (end == item.c_str()) bad(file, lines.where(), "bad face index '" + item + "'");
                // 1-based; negative counts back from the last vertex read so far.
                poly.push_back(i > 0 ? i - 1 : std::int64_t(mesh.points.size()) + i);
                if (i == 0) bad(file, lines.where(), "face index 0 (OBJ indices start at 1)");
            }
            addPolygon(mesh, poly, file, lines.where());
        }
        // vn, vt, o, g, s, usemtl, mtllib, l, p: ignored
    }
    return mesh;
}

/// Merges bit-identical positions (STL stores each triangle's corners separately).
class Welder {
public:
    explicit Welder(TriangleMesh& mesh) : mMesh(mesh) {}
    std::uint32_t add(float x, float y, float z) {
        Key k{};
        std::memcpy(&k.x, &x, 4);
        std::memcpy(&k.y, &y, 4);
        std::memcpy(&k.z, &z, 4);
        auto [it, inserted] = mMap.try_emplace(k, std::uint32_t(mMesh.points.size()));
        if (inserted) mMesh.points.emplace_back(x, y, z);
        return it->second;
    }

private:
    struct Key {
        std::uint32_t x, y, z;
        bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
    };
    struct Hash {
        std::size_t operator()(const Key& k) const {
            return std::size_t(k.x) * 73856093u ^ std::size_t(k.y) * 19349663u ^
                   std::size_t(k.z) * 83492791u;
        }
    };
    TriangleMesh& mMesh;
    std::unordered_map<Key, std::uint32_t, Hash> mMap;
};

template <typename T> T readLE(const char* p) {
    T v;
    std::memcpy(&v, p, sizeof(T)); // the project targets little-endian machines (x86-64, ARM64)
    return v;
}

TriangleMesh readStl(const std::vector<char>& bytes, const std::string& file) {
    TriangleMesh mesh;
    Welder weld(mesh);
    auto addTri = [&](const float* v, const std::string& where) {
        std::uint32_t idx[3];
        for (int c = 0; c < 3; ++c) {
            const float* p = v + 3 * c;
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
                bad(file, where, "vertex coordinate is not finite");
            idx[c] = weld.add(p[0], p[1], p[2]);
        }
        mesh.triangles.push_back({idx[0], idx[1], idx[2]});
    };
    if (bytes.size() >= 84) {
        const std::uint32_t n = readLE<std::uint32_t>(bytes.data() + 80);
        if (bytes.size() == 84 + std::uint64_t(n) * 50) {
            for (std::uint32_t t = 0; t < n; ++t) {
                const char* rec = bytes.data() + 84 + std::size_t(t) * 50 + 12; // skip the normal
                float v[9];
                for (int i = 0; i < 9; ++i) v[i] = readLE<float>(rec + 4 * i);
                addTri(v, "triangle " + std::to_string(t));
            }
            return mesh;
        }
    }
    const std::string head(bytes.begin(),
                           bytes.begin() + std::ptrdiff_t(std::min<std::size_t>(bytes.size(), 5)));
    if (lower(head) != "solid")
        bad(file, "",
            bytes.size() >= 84 ? "binary STL size does not match its triangle count (truncated?)"
                               : "too short for an STL file");
    Lines lines(bytes);
    std::istringstream line;
    float v[9];
    int corner = 0;
    while (lines.next(line)) {
        std::string tag;
        line >> tag;
        tag = lower(tag);
        if (tag == "vertex") {
            if (corner >= 3) bad(file, lines.where(), "more than 3 vertices in a facet");
            double x, y, z;
            if (!readXyz(line, x, y, z)) bad(file, lines.where(), "expected 3 vertex coordinates");
            v[3 * corner] = float(x), v[3 * corner + 1] = float(y), v[3 * corner + 2] = float(z);
            ++corner;
        } else if (tag == "endloop") {
            if (corner != 3) bad(file, lines.where(), "a facet needs exactly 3 vertices");
            addTri(v, lines.where());
            corner = 0;
        }
    }
    if (corner != 0) bad(file, "", "truncated inside a facet");
    return mesh;
}

struct PlyProperty {
    std::string name, type, countType; // countType non-empty for lists
};
struct PlyElement {
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> props;
};

int plySize(const std::string& t, const std::string& file) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
        t == "float32")
        return 4;
    if (t == "double" || t == "float64") return 8;
    bad(file, "header", "unknown property type '" + t + "'");
}

double plyValue(const char* p, const std::string& t) {
    if (t == "char" || t == "int8") return double(readLE<std::int8_t>(p));
    if (t == "uchar" || t == "uint8") return double(readLE<std::uint8_t>(p));
    if (t == "short" || t == "int16") return double(readLE<std::int16_t>(p));
    if (t == "ushort" || t == "uint16") return double(readLE<std::uint16_t>(p));
    if (t == "int" || t == "int32") return double(readLE<std::int32_t>(p));
    if (t == "uint" || t == "uint32") return double(readLE<std::uint32_t>(p));
    if (t == "float" || t == "float32") return double(readLE<float>(p));
    return readLE<double>(p);
}

TriangleMesh readPly(const std::vector<char>& bytes, const std::string& file) {
    // Header: lines up to "end_header".
    std::size_t pos = 0;
    auto headerLine = [&](std::string& s) {
        if (pos >= bytes.size()) bad(file, "header", "missing end_header");
        const auto* nl =
            static_cast<const char*>(std::memchr(bytes.data() + pos, '\n', bytes.size() - pos));
        const std::size_t end = nl ? std::size_t(nl - bytes.data()) : bytes.size();
        s.assign(bytes.data() + pos, end - pos);
        if (!s.empty() && s.back() == '\r') s.pop_back();
        pos = nl ? end + 1 : end; // a header without a final newline ends at the last byte
    };
    std::string s;
    headerLine(s);
    if (s != "ply") bad(file, "", "not a PLY file (no 'ply' magic)");
    std::string format;
    std::vector<PlyElement> elements;
    for (;;) {
        headerLine(s);
        std::istringstream in(s);
        std::string tag;
        in >> tag;
        if (tag == "end_header") break;
        if (tag == "format") {
            in >> format;
        } else if (tag == "element") {
            PlyElement e;
            if (!(in >> e.name >> e.count)) bad(file, "header", "bad element line '" + s + "'");
            elements.push_back(e);
        } else if (tag == "property") {
            if (elements.empty()) bad(file, "header", "property before any element");
            PlyProperty p;
            in >> p.type;
            if (p.type == "list") in >> p.countType >> p.type;
            in >> p.name;
            plySize(p.type, file);
            if (!p.countType.empty()) plySize(p.countType, file);
            elements.back().props.push_back(p);
        }
    }
    if (format == "binary_big_endian")
        bad(file, "header", "big-endian binary PLY is not supported; convert it to little-endian");
    const bool ascii = format == "ascii";
    if (!ascii && format != "binary_little_endian")
        bad(file, "header", "unknown format '" + format + "'");

    TriangleMesh mesh;
    std::vector<std::int64_t> poly;
    std::istringstream text;
    if (ascii) text.str(std::string(bytes.begin() + std::ptrdiff_t(pos), bytes.end()));
    std::vector<double> values;
    for (const PlyElement& e : elements) {
        const bool isVertex = e.name == "vertex";
        const bool isFace = e.name == "face";
        int ix = -1, iy = -1, iz = -1, iface = -1;
        for (int i = 0; i < int(e.props.size()); ++i) {
            const auto& p = e.props[std::size_t(i)];
            if (p.name == "x") ix = i;
            if (p.name == "y") iy = i;
            if (p.name == "z") iz = i;
            if (!p.countType.empty() && (p.name == "vertex_indices" || p.name == "vertex_index"))
                iface = i;
        }
        if (isVertex && (ix < 0 || iy < 0 || iz < 0))
            bad(file, "header", "vertex element lacks x, y or z");
        // A row of no properties reads nothing: a count of 2^64 of them must not loop.
        if (e.props.empty()) continue;
        for (std::uint64_t r = 0; r < e.count; ++r) {
            const std::string where = e.name + " " + std::to_string(r);
            values.assign(3, 0.0);
            for (int i = 0; i < int(e.props.size()); ++i) {
                const auto& p = e.props[std::size_t(i)];
                auto scalar = [&](const std::string& type) {
                    if (ascii) {
                        double v;
                        if (!(text >> v)) bad(file, where, "truncated or malformed");
                        return v;
                    }
                    const int n = plySize(type, file);
                    if (pos + std::size_t(n) > bytes.size()) bad(file, where, "truncated");
                    const double v = plyValue(bytes.data() + pos, type);
                    pos += std::size_t(n);
                    return v;
                };
                if (p.countType.empty()) {
                    const double v = scalar(p.type);
                    if (i == ix) values[0] = v;
                    if (i == iy) values[1] = v;
                    if (i == iz) values[2] = v;
                } else {
                    const double n = scalar(p.countType);
                    if (!(n >= 0 && n <= 1000000)) bad(file, where, "bad list size");
                    const bool indices = isFace && i == iface;
                    poly.resize(std::size_t(n));
                    for (auto& v : poly) {
                        const double x = scalar(p.type);
                        if (!indices) continue; // another list (texture coordinates, ...)
                        // Casting a double beyond int64's range is undefined: check it first.
                        if (!(x >= -9.2e18 && x <= 9.2e18) || x != std::floor(x))
                            bad(file, where,
                                "vertex index " + std::to_string(x) + " is not an integer");
                        v = std::int64_t(x);
                    }
                    if (indices) addPolygon(mesh, poly, file, where);
                }
            }
            if (isVertex) addPoint(mesh, values[0], values[1], values[2], file, where);
        }
    }
    return mesh;
}

} // namespace

bool isMeshPath(const std::string& path) {
    const std::string e = lowerExtension(path);
    return e == ".off" || e == ".obj" || e == ".stl" || e == ".ply";
}

TriangleMesh readMesh(const std::string& path) {
    if (!isMeshPath(path))
        throw InputError("readMesh: unknown mesh extension '" + lowerExtension(path) + "' of " +
                         nameOf(path) + "; expected .off, .obj, .stl or .ply");
    return decodeMesh(readAll(path), nameOf(path));
}

TriangleMesh decodeMesh(const std::vector<char>& bytes, const std::string& name) {
    const std::string ext = lowerExtension(name);
    if (!isMeshPath(name))
        throw InputError("readMesh: unknown mesh extension '" + ext + "' of " + name +
                         "; expected .off, .obj, .stl or .ply");
    const std::string& file = name;
    TriangleMesh mesh;
    if (ext == ".off")
        mesh = readOff(bytes, file);
    else if (ext == ".obj")
        mesh = readObj(bytes, file);
    else if (ext == ".stl")
        mesh = readStl(bytes, file);
    else
        mesh = readPly(bytes, file);
    if (mesh.triangles.empty())
        throw InputError("readMesh: " + file + " has no triangles (" +
                         std::to_string(mesh.points.size()) + " vertices, 0 faces)");
    return mesh;
}

void writeMesh(const TriangleMesh& mesh, const std::string& path, bool binary) {
    const std::string ext = lowerExtension(path);
    std::ostringstream out;
    out.precision(9);
    std::vector<std::uint8_t> bytes;
    auto put = [&](const void* p, std::size_t n) {
        const auto* b = static_cast<const std::uint8_t*>(p);
        bytes.insert(bytes.end(), b, b + n);
    };
    auto putFloats = [&](const Vec3& p) {
        const float f[3] = {float(p.x), float(p.y), float(p.z)};
        put(f, 12);
    };
    // The text formats in single precision too: 9 digits give a float back exactly.
    const auto xyz = [](const Vec3& p) {
        std::ostringstream o;
        o.precision(9);
        o << float(p.x) << ' ' << float(p.y) << ' ' << float(p.z);
        return o.str();
    };
    if (ext == ".off") {
        out << "OFF\n" << mesh.points.size() << ' ' << mesh.triangles.size() << " 0\n";
        for (const auto& p : mesh.points) out << xyz(p) << '\n';
        for (const auto& t : mesh.triangles)
            out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    } else if (ext == ".obj") {
        for (const auto& p : mesh.points) out << "v " << xyz(p) << '\n';
        for (const auto& t : mesh.triangles)
            out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
    } else if (ext == ".stl") {
        if (binary) {
            char header[80] = "binary STL written by adf";
            put(header, 80);
            const auto n = std::uint32_t(mesh.triangles.size());
            put(&n, 4);
            for (const auto& t : mesh.triangles) {
                const float zero[3] = {0.f, 0.f, 0.f};
                put(zero, 12);
                for (int c = 0; c < 3; ++c) putFloats(mesh.points[t[std::size_t(c)]]);
                const std::uint16_t attr = 0;
                put(&attr, 2);
            }
        } else {
            out << "solid adf\n";
            for (const auto& t : mesh.triangles) {
                out << "facet normal 0 0 0\nouter loop\n";
                for (int c = 0; c < 3; ++c) {
                    const auto& p = mesh.points[t[std::size_t(c)]];
                    out << "vertex " << xyz(p) << '\n';
                }
                out << "endloop\nendfacet\n";
            }
            out << "endsolid adf\n";
        }
    } else if (ext == ".ply") {
        out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
            << "element vertex " << mesh.points.size()
            << "\nproperty float x\nproperty float y\nproperty float z\n"
            << "element face " << mesh.triangles.size()
            << "\nproperty list uchar int vertex_indices\nend_header\n";
        if (binary) {
            const std::string h = out.str();
            out.str("");
            put(h.data(), h.size());
            for (const auto& p : mesh.points) putFloats(p);
            for (const auto& t : mesh.triangles) {
                const std::uint8_t n = 3;
                put(&n, 1);
                for (int c = 0; c < 3; ++c) {
                    const auto i = std::int32_t(t[std::size_t(c)]);
                    put(&i, 4);
                }
            }
        } else {
            for (const auto& p : mesh.points) out << xyz(p) << '\n';
            for (const auto& t : mesh.triangles)
                out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
        }
    } else {
        throw InputError("writeMesh: unknown mesh extension '" + ext + "'");
    }
    const std::string text = out.str();
    std::vector<std::uint8_t> all(text.begin(), text.end());
    all.insert(all.end(), bytes.begin(), bytes.end());
    writeFileAtomic(path, all);
}

} // namespace adf
