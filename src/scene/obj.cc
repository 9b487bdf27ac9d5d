// obj.cc - Wavefront OBJ files as sc_mesh, through tinyobjloader (Debian's
// libtinyobjloader-dev, 2.0.0rc10, float build). The behaviour is documented at
// sc_mesh_load_obj in mesh.h.
//
// tinyobjloader is lenient: a malformed number silently reads as 0, an index beyond the
// vertices is only a warning (and the face is then kept or dropped depending on its size).
// So the file is also checked here, line by line, before the mesh is built: every number of a
// v/vn/vt line must parse completely and be finite as a float, every face index must be a
// nonzero integer that resolves (relative indices against the elements defined so far, as
// tinyobjloader does; positive ones against the final counts, which allows forward
// references). The line numbers count '\n', '\r\n' and a lone '\r' as line ends, like
// tinyobjloader's reader. tinyobjloader's own error text (or its index warnings) is appended
// to the message when it reported something.
//
// No exception leaves this file: everything runs inside one try block.
#include "mesh.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cfloat>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <unordered_map>
#include <vector>
#if defined(__GLIBC__)
#include <locale.h>
#endif

#include <tiny_obj_loader.h>

namespace {

struct FileCloser {
    FILE *f;
    ~FileCloser()
    {
        if (f)
            std::fclose(f);
    }
};

// Reads the whole file; refuses non-regular files and files above the limit (checked with
// fstat before reading, and again while reading in case the file grows).
bool read_whole_file(const char *path, std::string &text, std::string &why)
{
    // O_NONBLOCK: opening a FIFO must not wait for a writer (it is then refused by fstat).
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        why = std::string("cannot open: ") + std::strerror(errno);
        return false;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        why = std::string("cannot stat: ") + std::strerror(errno);
        close(fd);
        return false;
    }
    if (!S_ISREG(st.st_mode)) {
        why = "not a regular file";
        close(fd);
        return false;
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl != -1)
        (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    FileCloser fc{fdopen(fd, "rb")};
    if (!fc.f) {
        why = std::string("cannot open: ") + std::strerror(errno);
        close(fd);
        return false;
    }
    if ((unsigned long long)st.st_size > SC_MESH_MAX_OBJ_BYTES) {
        why = "file is " + std::to_string((long long)st.st_size) +
              " bytes, larger than the limit of " + std::to_string(SC_MESH_MAX_OBJ_BYTES) +
              " bytes (256 MiB)";
        return false;
    }
    text.clear();
    text.reserve((size_t)st.st_size);
    char buf[65536];
    for (;;) {
        size_t n = std::fread(buf, 1, sizeof buf, fc.f);
        if (n > 0) {
            if (text.size() + n > SC_MESH_MAX_OBJ_BYTES) {
                why = "file grew beyond the limit of 256 MiB while being read";
                return false;
            }
            text.append(buf, n);
        }
        if (n < sizeof buf) {
            if (std::ferror(fc.f)) {
                why = std::string("read error: ") + std::strerror(errno);
                return false;
            }
            break;
        }
    }
    return true;
}

// tinyobjloader's multi-line text as one line.
std::string one_line(const std::string &s)
{
    std::string out;
    bool pending = false;
    for (char c : s) {
        if (c == '\n' || c == '\r') {
            pending = !out.empty();
            continue;
        }
        if (pending) {
            out += "; ";
            pending = false;
        }
        out += c;
    }
    return out;
}

// The lines of tinyobjloader's warnings that are about indices or faces.
std::string index_warnings(const std::string &warn)
{
    std::string out;
    size_t pos = 0;
    while (pos < warn.size()) {
        size_t e = warn.find('\n', pos);
        if (e == std::string::npos)
            e = warn.size();
        std::string line = warn.substr(pos, e - pos);
        if (line.find("out of bounds") != std::string::npos ||
            line.find("invalid vertex index") != std::string::npos ||
            line.find("Degenerated face") != std::string::npos) {
            if (!out.empty())
                out += "; ";
            out += line;
        }
        pos = e + 1;
    }
    return out;
}

bool is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

// A piece of the file's text (C++14: no std::string_view).
struct Sv {
    const char *p;
    size_t n;
    bool operator==(const char *s) const
    {
        return std::strlen(s) == n && std::memcmp(p, s, n) == 0;
    }
    bool operator!=(const char *s) const { return !(*this == s); }
    Sv sub(size_t b, size_t len) const { return Sv{p + b, len}; }
    std::string str() const { return std::string(p, n); }
};

// Splits a line into whitespace-separated tokens, up to a token that starts a comment.
void tokenize(Sv line, std::vector<Sv> &tok)
{
    tok.clear();
    size_t i = 0, n = line.n;
    while (i < n) {
        while (i < n && is_space(line.p[i]))
            i++;
        if (i >= n || line.p[i] == '#')
            break;
        size_t b = i;
        while (i < n && !is_space(line.p[i]))
            i++;
        tok.push_back(line.sub(b, i - b));
    }
}

bool ieq(Sv s, const char *lower)
{
    size_t n = std::strlen(lower);
    if (s.n != n)
        return false;
    for (size_t i = 0; i < n; i++) {
        char c = s.p[i];
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (c != lower[i])
            return false;
    }
    return true;
}

#if defined(__GLIBC__)
locale_t c_locale()
{
    static locale_t loc = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    return loc;
}
#endif

// 0: a finite float, -1: not a number, 1: a number that is not finite as a float (inf, nan,
// or out of range). Syntax: [+-] (digits [. digits] | . digits) [(e|E) [+-] digits].
int parse_real(Sv s, double &out)
{
    size_t i = 0, n = s.n;
    if (i < n && (s.p[i] == '+' || s.p[i] == '-'))
        i++;
    Sv rest = s.sub(i, n - i);
    if (ieq(rest, "inf") || ieq(rest, "infinity") || ieq(rest, "nan"))
        return 1;
    size_t mant = 0;
    while (i < n && is_digit(s.p[i]))
        i++, mant++;
    if (i < n && s.p[i] == '.') {
        i++;
        while (i < n && is_digit(s.p[i]))
            i++, mant++;
    }
    if (mant == 0)
        return -1;
    if (i < n && (s.p[i] == 'e' || s.p[i] == 'E')) {
        i++;
        if (i < n && (s.p[i] == '+' || s.p[i] == '-'))
            i++;
        size_t ed = 0;
        while (i < n && is_digit(s.p[i]))
            i++, ed++;
        if (ed == 0)
            return -1;
    }
    if (i != n)
        return -1;
    // The syntax is that of strtod in the C locale; convert in the C locale.
    std::string tmp = s.str();
    errno = 0;
#if defined(__GLIBC__)
    locale_t loc = c_locale();
    out = loc ? strtod_l(tmp.c_str(), nullptr, loc) : std::strtod(tmp.c_str(), nullptr);
#else
    out = std::strtod(tmp.c_str(), nullptr);
#endif
    if (!std::isfinite(out) || std::fabs(out) > (double)FLT_MAX)
        return 1;
    return 0;
}

// A nonzero-or-zero decimal integer [+-] digits (at most 18 digits).
bool parse_int(Sv s, long long &out)
{
    size_t i = 0, n = s.n;
    bool neg = false;
    if (i < n && (s.p[i] == '+' || s.p[i] == '-'))
        neg = s.p[i++] == '-';
    if (i == n || n - i > 18)
        return false;
    long long v = 0;
    for (; i < n; i++) {
        if (!is_digit(s.p[i]))
            return false;
        v = v * 10 + (s.p[i] - '0');
    }
    out = neg ? -v : v;
    return true;
}

std::string quote(Sv s)
{
    std::string q = "'";
    if (s.n > 40) {
        q.append(s.p, 40);
        q += "...";
    } else {
        q.append(s.p, s.n);
    }
    return q + "'";
}

struct Counts {
    long long v = 0, vt = 0, vn = 0;
};

// Calls fn(line_number, line) for every line; line ends as in tinyobjloader's safeGetline.
template <typename F> bool for_each_line(const std::string &text, F fn)
{
    size_t pos = 0, n = text.size();
    size_t line_no = 0;
    while (pos < n) {
        size_t e = pos;
        while (e < n && text[e] != '\n' && text[e] != '\r')
            e++;
        line_no++;
        if (!fn(line_no, Sv{text.data() + pos, e - pos}))
            return false;
        if (e < n && text[e] == '\r' && e + 1 < n && text[e + 1] == '\n')
            e++;
        pos = e + 1;
    }
    return true;
}

// Pass 1: numbers of v/vt/vn lines, and the element counts. Pass 2: faces.
bool check_text(const std::string &text, Counts &total, std::string &why, size_t &bad_line)
{
    std::vector<Sv> tok;
    bool ok = for_each_line(text, [&](size_t ln, Sv line) {
        tokenize(line, tok);
        if (tok.empty())
            return true;
        size_t lo, hi;
        long long *count;
        if (tok[0] == "v") {
            lo = 3, hi = 7, count = &total.v;
        } else if (tok[0] == "vt") {
            lo = 1, hi = 3, count = &total.vt;
        } else if (tok[0] == "vn") {
            lo = 3, hi = 3, count = &total.vn;
        } else {
            return true;
        }
        size_t nnum = tok.size() - 1;
        if (nnum < lo || nnum > hi) {
            why = "'" + tok[0].str() + "' line with " + std::to_string(nnum) +
                  " numbers (expected " + std::to_string(lo) +
                  (lo == hi ? std::string() : ".." + std::to_string(hi)) + ")";
            bad_line = ln;
            return false;
        }
        for (size_t i = 1; i < tok.size(); i++) {
            double d = 0.0;
            int pr = parse_real(tok[i], d);
            if (pr < 0) {
                why = "malformed number " + quote(tok[i]) + " in '" + tok[0].str() +
                      "' line";
                bad_line = ln;
                return false;
            }
            if (pr > 0 || !std::isfinite(d) || std::fabs(d) > (double)FLT_MAX) {
                why = "non-finite number " + quote(tok[i]) + " in '" + tok[0].str() +
                      "' line";
                bad_line = ln;
                return false;
            }
        }
        (*count)++;
        return true;
    });
    if (!ok)
        return false;

    Counts sofar;
    ok = for_each_line(text, [&](size_t ln, Sv line) {
        tokenize(line, tok);
        if (tok.empty())
            return true;
        if (tok[0] == "v") {
            sofar.v++;
            return true;
        }
        if (tok[0] == "vt") {
            sofar.vt++;
            return true;
        }
        if (tok[0] == "vn") {
            sofar.vn++;
            return true;
        }
        if (tok[0] != "f")
            return true;
        if (tok.size() < 4) {
            why = "face with " + std::to_string(tok.size() - 1) + " vertices (at least 3)";
            bad_line = ln;
            return false;
        }
        for (size_t i = 1; i < tok.size(); i++) {
            Sv t = tok[i];
            Sv part[3] = {{t.p, 0}, {t.p, 0}, {t.p, 0}};
            size_t np = 0, b = 0;
            for (size_t k = 0; k <= t.n; k++) {
                if (k == t.n || t.p[k] == '/') {
                    if (np == 3) {
                        np = 4;
                        break;
                    }
                    part[np++] = t.sub(b, k - b);
                    b = k + 1;
                }
            }
            // v, v/t, v//n, v/t/n
            bool shape_ok = np >= 1 && np <= 3 && part[0].n > 0 && !(np == 2 && part[1].n == 0) &&
                            !(np == 3 && part[2].n == 0);
            if (!shape_ok) {
                why = "malformed face vertex " + quote(t) + " (expected v, v/t, v//n or v/t/n)";
                bad_line = ln;
                return false;
            }
            static const char *const kind[3] = {"vertex", "texcoord", "normal"};
            static const char *const kinds[3] = {"vertices", "texcoords", "normals"};
            const long long have_sofar[3] = {sofar.v, sofar.vt, sofar.vn};
            const long long have_total[3] = {total.v, total.vt, total.vn};
            for (size_t k = 0; k < np; k++) {
                if (part[k].n == 0)
                    continue;
                long long ix;
                if (!parse_int(part[k], ix)) {
                    why = "malformed " + std::string(kind[k]) + " index " + quote(part[k]) +
                          " in face vertex " + quote(t);
                    bad_line = ln;
                    return false;
                }
                if (ix == 0) {
                    why = std::string(kind[k]) + " index 0 in face vertex " + quote(t) +
                          " (OBJ indices start at 1)";
                    bad_line = ln;
                    return false;
                }
                bool in_range = ix > 0 ? ix <= have_total[k] : -ix <= have_sofar[k];
                if (!in_range) {
                    why = std::string(kind[k]) + " index " + std::to_string(ix) +
                          " in face vertex " + quote(t) + " out of range (" +
                          std::to_string(ix > 0 ? have_total[k] : have_sofar[k]) + " " +
                          kinds[k] + (ix > 0 ? " in the file)" : " defined before the line)");
                    bad_line = ln;
                    return false;
                }
            }
        }
        return true;
    });
    return ok;
}

int fail(sc_mesh *m, char *err, size_t errlen, const std::string &msg)
{
    sc_mesh_free(m);
    sc_mesh_errorf(err, errlen, "%s", msg.c_str());
    return -1;
}

int load(sc_mesh *m, const char *path, char *err, size_t errlen)
{
    const std::string p(path);
    std::string text, why;
    if (!read_whole_file(path, text, why))
        return fail(m, err, errlen, p + ": " + why);

    tinyobj::ObjReaderConfig cfg;
    cfg.triangulate = true;
    cfg.vertex_color = false;
    tinyobj::ObjReader reader;
    bool parsed = reader.ParseFromString(text, std::string(), cfg);
    std::string tdiag = parsed ? index_warnings(reader.Warning()) : one_line(reader.Error());
    std::string tsuffix = tdiag.empty() ? std::string() : " (tinyobjloader: " + tdiag + ")";

    Counts total;
    size_t bad_line = 0;
    if (!check_text(text, total, why, bad_line))
        return fail(m, err, errlen, p + ":" + std::to_string(bad_line) + ": " + why + tsuffix);
    if (!parsed)
        return fail(m, err, errlen, p + ": tinyobjloader: " + tdiag);
    if (!tdiag.empty())
        return fail(m, err, errlen, p + ": tinyobjloader: " + tdiag);

    const tinyobj::attrib_t &at = reader.GetAttrib();
    const std::vector<tinyobj::shape_t> &shapes = reader.GetShapes();
    const size_t npos = at.vertices.size() / 3, nnor = at.normals.size() / 3,
                 ntex = at.texcoords.size() / 2;
    for (float f : at.vertices)
        if (!std::isfinite(f))
            return fail(m, err, errlen, p + ": non-finite vertex coordinate");
    for (float f : at.normals)
        if (!std::isfinite(f))
            return fail(m, err, errlen, p + ": non-finite normal coordinate");

    size_t ncorners = 0;
    for (const tinyobj::shape_t &s : shapes) {
        for (unsigned char fv : s.mesh.num_face_vertices)
            if (fv != 3)
                return fail(m, err, errlen,
                            p + ": tinyobjloader left a face with " + std::to_string(fv) +
                                " vertices after triangulation");
        ncorners += s.mesh.indices.size();
    }
    if (ncorners == 0)
        return fail(m, err, errlen, p + ": no faces" + tsuffix);
    if (ncorners % 3 != 0)
        return fail(m, err, errlen, p + ": tinyobjloader returned a partial triangle");
    const size_t ntris = ncorners / 3;
    if (ntris > UINT32_MAX / 3)
        return fail(m, err, errlen, p + ": too many triangles (" + std::to_string(ntris) + ")");

    bool file_normals = true;
    for (const tinyobj::shape_t &s : shapes)
        for (const tinyobj::index_t &ix : s.mesh.indices)
            if (ix.normal_index < 0)
                file_normals = false;

    // De-duplicate (position, normal) pairs (position only when the normals are computed).
    std::unordered_map<uint64_t, uint32_t> map;
    map.reserve(ncorners < npos ? ncorners : npos);
    std::vector<uint32_t> tri_idx;
    tri_idx.reserve(ncorners);
    std::vector<uint64_t> keys;
    for (const tinyobj::shape_t &s : shapes) {
        for (const tinyobj::index_t &ix : s.mesh.indices) {
            if (ix.vertex_index < 0 || (size_t)ix.vertex_index >= npos)
                return fail(m, err, errlen,
                            p + ": vertex index " + std::to_string(ix.vertex_index + 1) +
                                " out of range (" + std::to_string(npos) + " vertices)" +
                                tsuffix);
            if (file_normals && (size_t)ix.normal_index >= nnor)
                return fail(m, err, errlen,
                            p + ": normal index " + std::to_string(ix.normal_index + 1) +
                                " out of range (" + std::to_string(nnor) + " normals)" +
                                tsuffix);
            if (ix.texcoord_index >= 0 && (size_t)ix.texcoord_index >= ntex)
                return fail(m, err, errlen,
                            p + ": texcoord index " + std::to_string(ix.texcoord_index + 1) +
                                " out of range (" + std::to_string(ntex) + " texcoords)" +
                                tsuffix);
            uint64_t key = ((uint64_t)(uint32_t)ix.vertex_index << 32) |
                           (file_normals ? (uint64_t)(uint32_t)ix.normal_index : 0u);
            auto it = map.find(key);
            uint32_t v;
            if (it == map.end()) {
                if (keys.size() >= SC_MESH_MAX_VERTS)
                    return fail(m, err, errlen,
                                p + ": more than " + std::to_string(SC_MESH_MAX_VERTS) +
                                    " vertices");
                v = (uint32_t)keys.size();
                map.emplace(key, v);
                keys.push_back(key);
            } else {
                v = it->second;
            }
            tri_idx.push_back(v);
        }
    }

    if (sc_mesh_alloc(m, keys.size(), ntris, 0, path, err, errlen))
        return -1;
    for (size_t v = 0; v < keys.size(); v++) {
        size_t pi = (size_t)(keys[v] >> 32);
        m->x[v] = at.vertices[3 * pi];
        m->y[v] = at.vertices[3 * pi + 1];
        m->z[v] = at.vertices[3 * pi + 2];
        if (file_normals) {
            size_t ni = (size_t)(uint32_t)keys[v];
            double nx = at.normals[3 * ni], ny = at.normals[3 * ni + 1],
                   nz = at.normals[3 * ni + 2];
            double len = std::sqrt(nx * nx + ny * ny + nz * nz);
            if (len > 0.0 && std::isfinite(len)) {
                m->nx[v] = (float)(nx / len);
                m->ny[v] = (float)(ny / len);
                m->nz[v] = (float)(nz / len);
            } else {
                m->nx[v] = 0.0f;
                m->ny[v] = 0.0f;
                m->nz[v] = 1.0f;
            }
        }
    }
    std::memcpy(m->idx, tri_idx.data(), tri_idx.size() * sizeof(uint32_t));
    if (!file_normals && sc_mesh_compute_normals(m) != 0)
        return fail(m, err, errlen, p + ": out of memory computing normals");
    sc_mesh_cylindrical_uv(m);

    const char *base = std::strrchr(path, '/');
    base = base ? base + 1 : path;
    std::snprintf(m->name, sizeof m->name, "%s", base);
    return 0;
}

} // namespace

extern "C" int sc_mesh_load_obj(sc_mesh *m, const char *path, char *err, size_t errlen)
{
    if (!m) {
        sc_mesh_errorf(err, errlen, "%s: mesh pointer is NULL", path ? path : "(null)");
        return -1;
    }
    std::memset(m, 0, sizeof *m);
    if (!path) {
        sc_mesh_errorf(err, errlen, "(null): no path given");
        return -1;
    }
    try {
        return load(m, path, err, errlen);
    } catch (const std::bad_alloc &) {
        sc_mesh_free(m);
        sc_mesh_errorf(err, errlen, "%s: out of memory", path);
    } catch (const std::exception &e) {
        sc_mesh_free(m);
        sc_mesh_errorf(err, errlen, "%s: %s", path, e.what());
    } catch (...) {
        sc_mesh_free(m);
        sc_mesh_errorf(err, errlen, "%s: unexpected exception", path);
    }
    return -1;
}
