// End-to-end tests of the file formats through build/fbtrace: a render writes every format,
// an EXR type list holds every buffer with exact labels, a Maya IFF holds the colour and its
// depth, s types write a's files, sizes a format cannot hold stop the render before it starts,
// alpha association follows `premultiply` where a format can say so, and the formats golden
// scene covers every (format, type) pair of the registry.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "output/formats/exr.h"
#include "output/formats/format.h"
#include "tests/support/test_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

std::string fbtrace_cmd(const std::string& args) {
    return test::shell_quote((test::binary_dir() / "fbtrace").string()) + " " + args;
}

/// Two tagged squares (labels above 2^24), half covering an 8 × 4 image, behind the given
/// output statements; `options` go into the options block.
std::string scene(const std::string& outputs, const std::string& options = "") {
    std::string s =
        "options \"o\" samples 0 0 frame buffer 0 \"+rgba_fp\" \"fb0 content\" "
        "\"albedo\" ";
    s += options;
    s += " end options\n"
         "light \"l\" \"mib_light_point\" ( \"color\" 1 1 1 ) origin 0 0 0 end light\n"
         "instance \"li\" \"l\" end instance\n"
         "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.8 0.4 0.2 ) end material\n"
         "camera \"c\"\n";
    s += outputs;
    s += "  focal 1 aperture 1 aspect 2 resolution 8 4 end camera\n"
         "instance \"ci\" \"c\" end instance\n";
    const char* tags[2] = {"4294967295", "16777217"};
    for (int k = 0; k < 2; ++k) {
        const std::string x0 = k == 0 ? "-0.5" : "0", x1 = k == 0 ? "0" : "0.5";
        s += "object \"o" + std::to_string(k) + "\" tag " + tags[k] + " group " + x0 + " -0.2 -2 " +
             x1 + " -0.2 -2 " + x1 + " 0.2 -2 " + x0 +
             " 0.2 -2 v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n";
        s += "instance \"i" + std::to_string(k) + "\" \"o" + std::to_string(k) +
             "\" material \"m\" end instance\n";
    }
    s += "instgroup \"r\" \"ci\" \"li\" \"i0\" \"i1\" end instgroup render \"r\" \"ci\" \"o\"\n";
    return s;
}

test::RunResult render(const test::TempDir& dir, const std::string& text,
                       const std::string& extra = "") {
    test::write_text(dir / "s.mi", text);
    return test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --quiet --outdir " +
                                 test::shell_quote(dir.path().string()) + extra));
}

std::optional<fb::TypedImage> read_back(const fs::path& p) {
    const auto bytes = test::read_bytes(p);
    const output::FormatDesc* f = output::detect_format(bytes, p.string());
    if (!f || !f->read) return std::nullopt;
    std::string error;
    auto im = f->read(bytes, p.string(), error);
    EXPECT_TRUE(im) << error;
    return im;
}

// Every lasting format of the registry that can hold the scene's 8 x 4 image (not the
// Quantel frames, see quantel.mi, nor picture, which refuses), each with its default type
// (no type in the statement) and a file name of its first extension; read back where a
// reader exists, with the file its reader needs beside it (Zpic's pic).
TEST(Formats, OneRenderWritesEveryFormat) {
    test::TempDir dir;
    std::vector<std::pair<const output::FormatDesc*, std::string>> files;
    std::string outputs;
    for (const output::FormatDesc& f : output::formats()) {
        std::string why;
        if (!f.lasting || !output::fits_size(f, 8, 4, output::default_type(f), why)) continue;
        const std::string stem = "w_" + std::string(f.keyword) + ".";
        const std::string file =
            stem + std::string(f.extensions.empty() ? f.keyword : f.extensions.front());
        files.push_back({&f, file});
        outputs += "  output \"" + std::string(f.keyword) + "\" \"" + file + "\"\n";
        if (!f.sidecar.empty()) {
            const output::FormatDesc& beside = *output::find_format(f.sidecar);
            outputs += "  output \"" + std::string(beside.keyword) + "\" \"" + stem +
                       std::string(beside.extensions.front()) + "\"\n";
        }
    }
    EXPECT_EQ(files.size(), output::formats().size() - 4);  // null, picture, qntpal, qntntsc
    const auto r = render(dir, scene(outputs));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const auto& [format, file] : files) {
        SCOPED_TRACE(file);
        ASSERT_TRUE(fs::exists(dir / file));
        if (!format->read) continue;
        const auto im = read_back(dir / file);
        ASSERT_TRUE(im);
        EXPECT_EQ(im->width, 8);
        EXPECT_EQ(im->height, 4);
    }
}

TEST(Formats, ExrTypeListHoldsEveryBufferWithExactLabels) {
    test::TempDir dir;
    const auto r = render(dir, scene("  output \"+rgba,-z,n,m,tag,coverage,fb0\" \"exr\" "
                                     "compress \"piz\" \"all.exr\"\n"
                                     "  output \"tag\" \"tt\" \"l.tt\"\n"
                                     "  output \"-z\" \"zt\" \"d.zt\"\n",
                                     "motion on"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const test::RunResult hdr =
        test::run("timeout 60 exrheader " + test::shell_quote((dir / "all.exr").string()));
    ASSERT_EQ(hdr.exit_code, 0) << hdr.err;
    for (const char* ch : {"R,", "G,", "B,", "A,", "Z,", "N.X,", "N.Y,", "N.Z,", "motion.X,",
                           "motion.Y,", "motion.Z,", "tag, 32-bit unsigned integer", "coverage,",
                           "albedo.R,", "albedo.A,", "compression (type compression): piz"})
        EXPECT_NE(hdr.out.find(ch), std::string::npos) << ch << "\n" << hdr.out;
    std::string error;
    const auto layers =
        output::exr_format().read_layers(test::read_bytes(dir / "all.exr"), "all.exr", error);
    ASSERT_TRUE(layers) << error;
    const auto layer = [&](const std::string& label) -> const fb::TypedImage& {
        for (const auto& l : *layers)
            if (l.label == label) return l.image;
        ADD_FAILURE() << "no layer " << label;
        return layers->front().image;
    };
    // The same labels and depths as the mental images files of the same render.
    const auto tt = read_back(dir / "l.tt");
    const auto zt = read_back(dir / "d.zt");
    ASSERT_TRUE(tt && zt);
    EXPECT_EQ(layer("tag").bytes, tt->bytes);
    EXPECT_EQ(layer("Z").bytes, zt->bytes);
    bool big = false;
    for (int x = 0; x < 8; ++x)
        big = big || layer("tag").uint_at(x, 2, 0) == 4294967295u;
    EXPECT_TRUE(big);
    EXPECT_EQ(layer("RGBA").type, fb::DataTypeId::kRgba);
    EXPECT_EQ(layer("albedo").type, fb::DataTypeId::kRgbaFp);
}

TEST(Formats, SizesAFormatCannotHoldStopBeforeRendering) {
    test::TempDir dir;
    const auto r = render(dir, scene("  output \"ct\" \"a.ct\"\n  output \"exr\" \"a.exr\"\n"),
                          " --resolution 70000 2");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("s.mi:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("\"ct\" cannot hold a 70000x2 image (at most 65535 pixels a side)"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "a.ct"));
    EXPECT_FALSE(fs::exists(dir / "a.exr"));  // nothing rendered, nothing written
}

TEST(Formats, AlphaAssociationFollowsPremultiplyWhereTheFormatCanSaySo) {
    // Half-covered edge pixels have alpha between 0 and 1; compare straight and premultiplied
    // files of the same render.
    for (bool premultiply : {true, false}) {
        SCOPED_TRACE(premultiply ? "premultiply on" : "premultiply off");
        test::TempDir dir;
        const auto r = render(dir,
                              scene("  output \"rgba_fp\" \"ct\" \"f.ct\"\n"
                                    "  output \"rgba_h\" \"exr\" \"a.exr\"\n"
                                    "  output \"rgba\" \"png\" \"a.png\"\n"
                                    "  output \"rgba\" \"tif\" \"a.tif\"\n",
                                    premultiply ? "premultiply on" : "premultiply off"),
                              " --samples 2 2");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto tags = test::run("tiffdump " + test::shell_quote((dir / "a.tif").string()));
        EXPECT_NE(tags.out.find(premultiply ? "ExtraSamples (338) SHORT (3) 1<1>"
                                            : "ExtraSamples (338) SHORT (3) 1<2>"),
                  std::string::npos)
            << tags.out;
        const auto ct = read_back(dir / "f.ct");
        const auto exr = read_back(dir / "a.exr");
        const auto png = read_back(dir / "a.png");
        ASSERT_TRUE(ct && exr && png);
        int partial = 0;
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 8; ++x) {
                const float a = ct->float_at(x, y, 3);
                if (!(a > 0.05f && a < 0.95f)) continue;
                ++partial;
                const float stored = ct->float_at(x, y, 0);  // as `premultiply` says
                const float assoc = premultiply ? stored : stored * a;
                const float straight = premultiply ? stored / a : stored;
                // OpenEXR always holds associated colour, PNG always straight colour.
                EXPECT_NEAR(exr->float_at(x, y, 0), assoc, 2e-3f * std::max(1.0f, assoc));
                EXPECT_NEAR(png->uint_at(x, y, 0) / 255.0f, std::min(straight, 1.0f), 1.0f / 255);
            }
        EXPECT_GT(partial, 0);
    }
}

// `output "+rgba,z" "iff"`: the colour the same as a colour-only iff of the render, the depth
// (ZBUF, 1/depth) the zt file's depth within float rounding, no hit 0.
TEST(Formats, IffHoldsTheColourAndItsDepth) {
    test::TempDir dir;
    const auto r = render(dir, scene("  output \"+rgba,z\" \"iff\" \"both.iff\"\n"
                                     "  output \"rgba\" \"iff\" \"colour.iff\"\n"
                                     "  output \"z\" \"zt\" \"d.zt\"\n"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string error;
    const auto layers = output::find_format("iff")->read_layers(test::read_bytes(dir / "both.iff"),
                                                                "both.iff", error);
    ASSERT_TRUE(layers) << error;
    ASSERT_EQ(layers->size(), 2u);
    const auto colour = read_back(dir / "colour.iff");
    const auto zt = read_back(dir / "d.zt");
    ASSERT_TRUE(colour && zt);
    EXPECT_EQ((*layers)[0].image.bytes, colour->bytes);
    const fb::TypedImage& z = (*layers)[1].image;
    int hits = 0, empty = 0;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x) {
            const float want = zt->float_at(x, y, 0);
            (want == 0 ? empty : hits) += 1;
            EXPECT_NEAR(z.float_at(x, y, 0), want, 2.5e-7f * want) << x << " " << y;
        }
    EXPECT_GT(hits, 0);
    EXPECT_GT(empty, 0);
    // One colour and one depth at most; formats of one type name the ones that hold several.
    for (const char* bad : {"\"z\" \"iff\"", "\"rgba,rgb\" \"iff\"", "\"rgba,z\" \"tga\""}) {
        const auto refused = render(dir, scene(std::string("  output ") + bad + " \"x\"\n"));
        EXPECT_EQ(refused.exit_code, 2) << bad;
        EXPECT_NE(refused.err.find("s.mi:"), std::string::npos) << refused.err;
    }
    const auto refused = render(dir, scene("  output \"rgba,z\" \"tga\" \"x.tga\"\n"));
    EXPECT_NE(refused.err.find("(formats that hold several: iff, exr)"), std::string::npos)
        << refused.err;
}

// s, s_16, s_fp are a, a_16, a_fp (the seed's table): the same files, byte for byte.
TEST(Formats, AlphaSynonymsWriteTheFilesOfAlpha) {
    test::TempDir dir;
    const auto r = render(dir, scene("  output \"a\" \"st\" \"a.st\"\n"
                                     "  output \"s\" \"st\" \"s.st\"\n"
                                     "  output \"a_16\" \"map\" \"a16.map\"\n"
                                     "  output \"s_16\" \"map\" \"s16.map\"\n"
                                     "  output \"rgb,a_fp\" \"exr\" \"afp.exr\"\n"
                                     "  output \"rgb,s_fp\" \"exr\" \"sfp.exr\"\n",
                                     "gamma 2.2 dither on"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(test::read_bytes(dir / "s.st"), test::read_bytes(dir / "a.st"));
    EXPECT_EQ(test::read_bytes(dir / "s16.map"), test::read_bytes(dir / "a16.map"));
    EXPECT_EQ(test::read_bytes(dir / "sfp.exr"), test::read_bytes(dir / "afp.exr"));
    // Alpha, not a luma: partly covered pixels, 0 where nothing was hit, 1 inside.
    const auto st = read_back(dir / "s.st");
    ASSERT_TRUE(st);
    std::set<std::uint32_t> values;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x)
            values.insert(st->uint_at(x, y, 0));
    EXPECT_TRUE(values.count(0) && values.count(255)) << values.size();
}

// tests/e2e/scenes/formats.mi writes every format with every type it accepts (and iff's depth
// beside its colour); map (five types of twenty), null (nothing lasting), the Quantel frames
// (quantel.mi) and picture (refused) excepted.
TEST(Formats, GoldenSceneWritesEveryFormatWithEveryTypeItAccepts) {
    const std::string text =
        test::read_text(fs::path(FBTRACE_SOURCE_DIR) / "tests/e2e/scenes/formats.mi");
    std::set<std::pair<std::string, fb::DataTypeId>> written;
    const std::regex statement(R"re(output\s+"([^"]*)"\s+"([^"]+)")re");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), statement);
         it != std::sregex_iterator(); ++it) {
        const std::string format = (*it)[2];
        std::string list = (*it)[1];
        for (std::size_t at = 0; at <= list.size();) {
            const std::size_t comma = std::min(list.find(',', at), list.size());
            std::string item = list.substr(at, comma - at);
            if (!item.empty() && (item[0] == '+' || item[0] == '-')) item.erase(0, 1);
            if (const auto t = fb::find_data_type(item))
                written.insert({format, fb::canonical_type(*t)});
            at = comma + 1;
        }
    }
    int pairs = 0;
    for (const output::FormatDesc& f : output::formats()) {
        const std::string k(f.keyword);
        // What the rows say: nothing lasting (null), one frame size (Quantel: quantel.mi),
        // refused at any size (picture), any type (map: a sample of them).
        std::string why;
        if (!f.lasting || f.frame_size.first != 0 ||
            !output::fits_size(f, 8, 4, output::default_type(f), why) ||
            f.types == output::every_type())
            continue;
        std::vector<fb::DataTypeId> types = f.types;
        types.insert(types.end(), f.beside_types.begin(), f.beside_types.end());
        for (fb::DataTypeId t : types) {
            EXPECT_TRUE(written.count({k, t}))
                << "formats.mi writes no \"" << fb::data_type(t).name << "\" \"" << k << "\"";
            ++pairs;
        }
    }
    EXPECT_GT(pairs, 80);
}

// Raster motion for compositors (docs/semantics.md, docs/compositing.md): a square facing the
// camera 5 units away moves by (0.5, 0.25) over the shutter, by its instance's motion
// transform, by the motion of its vertices, or seen from a camera moving the other way. At
// 8 pixels a unit, every hit sample's raster motion is (4, 2) pixels. The test checks it
// against that, and against the world-space `m` the same file holds, projected by the test's
// own pin-hole camera at the pixel's depth. It also checks Nuke's and Blender's channel names
// and signs, by name, through OpenImageIO.
std::string moving_square(const std::string& how) {
    // The square spans x, y in [-1, 1] at z = -5; the camera sits at the origin looking down
    // -z (focal 1, aperture 1, 40 x 40: 8 pixels a unit at that depth).
    const bool vertices = how == "vertex";
    std::string s =
        "options \"o\" samples 1 1 motion on shutter 0 1 jitter 1\n"
        "  frame buffer 0 \"+rgba_fp\" \"fb0 content\" \"raster_motion\"\n"
        "  frame buffer 1 \"-rgba_h\" \"fb1 content\" \"blender_vector\"\nend options\n"
        "camera \"c\"\n"
        "  output \"-m,-z,coverage,fb0,fb1\" \"exr\" \"mv.exr\"\n"
        "  focal 1 aperture 1 aspect 1 resolution 40 40 clip 0.1 100\nend camera\n"
        "instance \"ci\" \"c\"";
    if (how == "camera") s += " motion transform 1 0 0 0 0 1 0 0 0 0 1 0 0.5 0.25 0 1";
    s += " end instance\n";
    s += "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.5 0.5 0.5 ) end material\n"
         "object \"sq\" tag 7 group -1 -1 -5  1 -1 -5  1 1 -5  -1 1 -5 ";
    if (vertices) s += " 0.5 0.25 0 ";
    s += vertices ? "v 0 m 4 v 1 m 4 v 2 m 4 v 3 m 4" : "v 0 v 1 v 2 v 3";
    s += " c 0 1 2 3 end group end object\n"
         "instance \"sq_i\" \"sq\" material \"m\"";
    if (how == "instance") s += " motion transform 1 0 0 0 0 1 0 0 0 0 1 0 -0.5 -0.25 0 1";
    s += " end instance\n"
         "instgroup \"root\" \"ci\" \"sq_i\" end instgroup\n"
         "render \"root\" \"ci\" \"o\"\n";
    return s;
}

TEST(Formats, RasterMotionIsPixelsPerFrameInNukesAndBlendersChannels) {
    const std::string script = R"(import sys, math
import OpenImageIO as oiio
inp = oiio.ImageInput.open(sys.argv[1])
spec = inp.spec()
names = list(spec.channelnames)
def ch(n):
    i = spec.channelindex(n)
    return inp.read_image(0, 0, i, i + 1, oiio.FLOAT).flatten()
c = {n: ch(n) for n in ['Z', 'coverage', 'motion.X', 'motion.Y', 'motion.Z', 'forward.u',
     'forward.v', 'backward.u', 'backward.v', 'Vector.X', 'Vector.Y', 'Vector.Z', 'Vector.W']}
w, h = spec.width, spec.height
def raster(p):  # the test's camera: at the origin, looking down -z, focal 1, aperture 1
    return ((p[0] / -p[2] + 0.5) * w, (p[1] / -p[2] + 0.5) * h)
n = 0
err_fixed = err_m = err_back = err_vec = 0.0
for row in range(h):
    for x in range(w):
        i = row * w + x
        if c['coverage'][i] != 1.0 or c['Z'][i] <= 0:
            continue
        n += 1
        fu, fv = c['forward.u'][i], c['forward.v'][i]
        err_fixed = max(err_fixed, abs(fu - 4), abs(fv - 2))
        # The pixel's centre (raster y up: file row 0 is the top) at its depth, moved by m.
        y = h - 1 - row
        z = c['Z'][i]
        p0 = (((x + 0.5) / w - 0.5) * z, ((y + 0.5) / h - 0.5) * z, -z)
        m = (c['motion.X'][i], c['motion.Y'][i], c['motion.Z'][i])
        r0 = raster(p0)
        r1 = raster((p0[0] + m[0], p0[1] + m[1], p0[2] + m[2]))
        err_m = max(err_m, abs(fu - (r1[0] - r0[0])), abs(fv - (r1[1] - r0[1])))
        err_back = max(err_back, abs(c['backward.u'][i] + fu), abs(c['backward.v'][i] + fv))
        vec = (c['Vector.X'][i], c['Vector.Y'][i], c['Vector.Z'][i], c['Vector.W'][i])
        err_vec = max(err_vec, *(abs(vec[k] - (-4, -2, -4, -2)[k]) for k in range(4)))
print(n, err_fixed, err_m, err_back, err_vec)
)";
    for (const char* how : {"instance", "vertex", "camera"}) {
        SCOPED_TRACE(how);
        test::TempDir dir;
        test::write_text(dir / "s.mi", moving_square(how));
        const auto r =
            test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) +
                                  " --quiet --outdir " + test::shell_quote(dir.path().string())));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::string file = (dir / "mv.exr").string();
        // Nuke's and Blender's channel names, by name, and the metadata that states them.
        const auto hdr = test::run("timeout 60 exrheader " + test::shell_quote(file));
        ASSERT_EQ(hdr.exit_code, 0) << hdr.err;
        for (const char* line :
             {"    forward.u, 32-bit floating-point", "    forward.v, 32-bit floating-point",
              "    backward.u, 32-bit floating-point", "    backward.v, 32-bit floating-point",
              "    Vector.X, 16-bit floating-point", "    Vector.W, 16-bit floating-point",
              "fbtrace/raster_motion (type string): \"type=rgba_fp; buffer=+fb0; raster motion",
              "fbtrace/blender_vector (type string): \"type=rgba_h; buffer=-fb1; raster motion"})
            EXPECT_NE(hdr.out.find(line), std::string::npos) << line << "\n" << hdr.out;
        const auto py = test::run("timeout 60 /usr/bin/python3 -c " + test::shell_quote(script) +
                                  " " + test::shell_quote(file));
        ASSERT_EQ(py.exit_code, 0) << "OpenImageIO Python (python3-openimageio): " << py.err;
        int pixels = 0;
        double fixed = 1, from_m = 1, back = 1, vec = 1;
        ASSERT_EQ(std::sscanf(py.out.c_str(), "%d %lf %lf %lf %lf", &pixels, &fixed, &from_m, &back,
                              &vec),
                  5)
            << py.out;
        EXPECT_GT(pixels, 100) << py.out;  // of the 16 x 16 the square covers
        EXPECT_LT(fixed, 1e-3) << py.out;
        EXPECT_LT(from_m, 1e-3) << py.out;
        EXPECT_EQ(back, 0.0) << py.out;
        EXPECT_LT(vec, 4e-3) << py.out;  // rgba_h: half precision
        // fbtrace reads both layers back by their content's name.
        std::string error;
        const auto layers =
            output::exr_format().read_layers(test::read_bytes(dir / "mv.exr"), file, error);
        ASSERT_TRUE(layers) << error;
        std::set<std::string> labels;
        for (const auto& l : *layers)
            labels.insert(l.label);
        EXPECT_TRUE(labels.count("raster_motion") && labels.count("blender_vector"))
            << testing::PrintToString(labels);
    }
}

// Cryptomatte (docs/compositing.md): three overlapping triangles with slanted edges, so that
// pixels hold fractions of up to three objects. Each object has its own material and label,
// and its material's fb0 constant is 1 in one channel: the `+fb0` filtered average is then,
// per pixel, the pixel filter's weighted fraction of the samples on each object, computed by
// the colour path's code, not Cryptomatte's. A decoder written here from the specification
// (its own MurmurHash3, float conversion and manifest reading) must find those fractions in
// every layer, with a box filter and with a wide Gaussian whose weights reach the neighbours.
std::string crypto_scene() {
    return "options \"o\" samples 2 2 jitter 1\n  frame buffer 0 \"+rgba_fp\"\nend options\n"
           "camera \"c\"\n"
           "  output \"crypto_object,crypto_material,crypto_label,+fb0,+rgba_fp\" \"exr\" "
           "\"crypto.exr\"\n"
           "  output \"crypto_label\" \"exr\" \"one.exr\" ranks 1\n"
           "  output \"crypto_object\" \"exr\" ranks 3 rankdata \"data.exr\"\n"
           "  focal 1 aperture 1 aspect 1 resolution 40 40 clip 0.1 100\nend camera\n"
           "instance \"ci\" \"c\" end instance\n"
           "material \"red\" \"mib_illum_lambert\" ( \"diffuse\" 1 0 0, \"fb0\" 1 0 0 0 ) "
           "end material\n"
           "material \"green\" \"mib_illum_lambert\" ( \"diffuse\" 0 1 0, \"fb0\" 0 1 0 0 ) "
           "end material\n"
           "material \"blue\" \"mib_illum_lambert\" ( \"diffuse\" 0 0 1, \"fb0\" 0 0 1 0 ) "
           "end material\n"
           // Labels 2^24 and 2^24 + 1 are one float: their names must still hash apart.
           "object \"ta\" tag 16777216 group -2 -1.7 -5  1.9 -1.2 -5  -0.3 2.1 -5 "
           "v 0 v 1 v 2 p 0 1 2 end group end object\n"
           "object \"tb\" tag 16777217 group -1.1 -2.2 -4.5  2.3 0.4 -4.5  -1.6 1.3 -4.5 "
           "v 0 v 1 v 2 p 0 1 2 end group end object\n"
           "object \"tc\" tag 5 group -0.4 -0.6 -4  1.2 -0.1 -4  0.3 1.4 -4 "
           "v 0 v 1 v 2 p 0 1 2 end group end object\n"
           "namespace \"set\"\n"
           "instance \"a\" \"ta\" material \"red\" end instance\n"
           "end namespace\n"
           "instance \"b\" \"tb\" material \"green\" end instance\n"
           "instance \"c\" \"tc\" material \"blue\" end instance\n"
           "instgroup \"root\" \"ci\" \"set::a\" \"b\" \"c\" end instgroup\n"
           "render \"root\" \"ci\" \"o\"\n";
}

TEST(Formats, CryptomatteCoverageIsTheFiltersExactShareOfEachObjectsSamples) {
    const std::string script = R"(import sys, json, numpy
import OpenImageIO as oiio
def mmh3(data, seed=0):  # MurmurHash3_x86_32, from its published description
    m = 0xffffffff
    c1, c2 = 0xcc9e2d51, 0x1b873593
    rotl = lambda x, r: ((x << r) | (x >> (32 - r))) & m
    h = seed
    n = len(data) // 4 * 4
    for i in range(0, n, 4):
        k = int.from_bytes(data[i:i + 4], 'little')
        k = rotl(k * c1 & m, 15) * c2 & m
        h = (rotl(h ^ k, 13) * 5 + 0xe6546b64) & m
    k = 0
    for j, b in enumerate(data[n:]):
        k |= b << (8 * j)
    if len(data) % 4:
        h ^= rotl(k * c1 & m, 15) * c2 & m
    h ^= len(data)
    h = (h ^ (h >> 16)) * 0x85ebca6b & m
    h = (h ^ (h >> 13)) * 0xc2b2ae35 & m
    return h ^ (h >> 16)
def id_bits(name):  # the specification's uint32_to_float32, as the float's bits
    h = mmh3(name.encode())
    e = min(max((h >> 23) & 255, 1), 254)
    return (h & 0x807fffff) | (e << 23)
assert mmh3(b'') == 0 and mmh3(b'hello') == 0x248bfa47
assert mmh3(b'The quick brown fox jumps over the lazy dog') == 0x2e4ff723
def read(path):
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT).reshape(-1, spec.nchannels)
    return spec, pixels, pixels.view(numpy.uint32)  # ids: their float bits
def layers(spec, pixels, bits):
    attrs = {a.name: a.value for a in spec.extra_attribs}
    names = list(spec.channelnames)
    out = {}
    for key, name in attrs.items():
        if not (key.startswith('cryptomatte/') and key.endswith('/name')):
            continue
        k = key.split('/')[1]
        assert k == ('%08x' % mmh3(name.encode()))[:7], key
        assert attrs['cryptomatte/%s/hash' % k] == 'MurmurHash3_32'
        assert attrs['cryptomatte/%s/conversion' % k] == 'uint32_to_float32'
        manifest = json.loads(attrs['cryptomatte/%s/manifest' % k])
        for n, hexid in manifest.items():
            assert int(hexid, 16) == id_bits(n), (n, hexid)
        ranks = []  # (id channel, coverage channel)
        for level in range(100):
            for a, b in (('R', 'G'), ('B', 'A')):
                ia, ib = '%s%02d.%s' % (name, level, a), '%s%02d.%s' % (name, level, b)
                if ia in names and ib in names:
                    ranks.append((names.index(ia), names.index(ib)))
        decoded = []
        for p in range(pixels.shape[0]):
            cov = {}
            last = 2.0
            for i, c in ranks:
                if pixels[p, c] == 0.0:
                    continue
                assert pixels[p, c] <= last  # most coverage first
                last = pixels[p, c]
                cov[int(bits[p, i])] = float(pixels[p, c])
            decoded.append(cov)
        out[name] = (manifest, decoded, len(ranks))
    return out
spec, px, bits = read(sys.argv[1])
got = layers(spec, px, bits)
names = list(spec.channelnames)
fb0 = [names.index('fb0.' + c) for c in 'RGB']
alpha = names.index('A')
groups = {'CryptoObject': ['set::a', 'b', 'c'], 'CryptoMaterial': ['red', 'green', 'blue'],
          'CryptoLabel': ['tag 16777216', 'tag 16777217', 'tag 5']}
assert sorted(got) == sorted(groups), sorted(got)
worst = 0.0
mixed = 0
for layer, members in groups.items():
    manifest, decoded, nranks = got[layer]
    assert nranks == 6, nranks
    for n in members:
        assert n in manifest, (layer, n, manifest)
    ids = [id_bits(n) for n in members]
    assert len(set(ids)) == 3
    for p, cov in enumerate(decoded):
        assert set(cov) <= set(ids), (layer, p, cov)
        for k in range(3):
            worst = max(worst, abs(cov.get(ids[k], 0.0) - float(px[p, fb0[k]])))
        worst = max(worst, abs(sum(cov.values()) - float(px[p, alpha])))
        if len(cov) >= 2:
            mixed += 1
# A statement's own ranks: one pair, rank 0 of the same pixels.
spec1, px1, bits1 = read(sys.argv[2])
one = layers(spec1, px1, bits1)['CryptoLabel']
assert one[2] == 1 and sorted(spec1.channelnames) == ['CryptoLabel00.G', 'CryptoLabel00.R']
for p, cov in enumerate(one[1]):
    full = got['CryptoLabel'][1][p]
    if full:
        top = max(full.items(), key=lambda kv: kv[1])
        assert cov.get(top[0]) == top[1], (p, cov, full)
# `rankdata`: each rank's depth, normal and motion are its object's (flat, static triangles
# facing the camera at depths 5, 4.5 and 4).
spec2, px2, bits2 = read(sys.argv[3])
names2 = list(spec2.channelnames)
depth = {id_bits('set::a'): 5.0, id_bits('b'): 4.5, id_bits('c'): 4.0}
checked = 0
for p in range(px2.shape[0]):
    for r in range(3):
        level, (a, b) = r // 2, (('R', 'G'), ('B', 'A'))[r % 2]
        i, c = names2.index('CryptoObject%02d.%s' % (level, a)), names2.index('CryptoObject%02d.%s' % (level, b))
        v = [px2[p, names2.index('CryptoObjectRank%02d.%s' % (r, n))]
             for n in ('Z', 'N.X', 'N.Y', 'N.Z', 'motion.X', 'motion.Y', 'motion.Z')]
        if px2[p, c] == 0.0:
            assert v == [0.0] * 7, (p, r, v)
            continue
        want = depth[int(bits2[p, i])]
        assert abs(v[0] - want) < 1e-5 * want and abs(v[3] - 1) < 1e-6, (p, r, v, want)
        assert max(abs(x) for x in v[1:3] + v[4:]) < 1e-6, (p, r, v)
        checked += 1
assert checked > 700, checked
print(worst, mixed)
)";
    for (const char* filter : {"", " --filter gauss 3 3"}) {
        SCOPED_TRACE(filter);
        test::TempDir dir;
        test::write_text(dir / "s.mi", crypto_scene());
        const auto r =
            test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + filter +
                                  " --quiet --outdir " + test::shell_quote(dir.path().string())));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::string file = (dir / "crypto.exr").string();
        const auto py = test::run("timeout 120 /usr/bin/python3 -c " + test::shell_quote(script) +
                                  " " + test::shell_quote(file) + " " +
                                  test::shell_quote((dir / "one.exr").string()) + " " +
                                  test::shell_quote((dir / "data.exr").string()));
        ASSERT_EQ(py.exit_code, 0) << "OpenImageIO Python (python3-openimageio): " << py.err;
        double worst = 1;
        int mixed = 0;
        ASSERT_EQ(std::sscanf(py.out.c_str(), "%lf %d", &worst, &mixed), 2) << py.out;
        EXPECT_LT(worst, 1e-6) << py.out;
        EXPECT_GT(mixed, 50) << py.out;  // pixels where two or more objects share the coverage
        // exrheader sees the channels and the specification's metadata.
        const auto hdr = test::run("timeout 60 exrheader " + test::shell_quote(file));
        ASSERT_EQ(hdr.exit_code, 0) << hdr.err;
        for (const char* line :
             {"    CryptoObject00.R, 32-bit floating-point",
              "    CryptoLabel02.A, 32-bit floating-point",
              "/name (type string): \"CryptoMaterial\"", "/hash (type string): \"MurmurHash3_32\""})
            EXPECT_NE(hdr.out.find(line), std::string::npos) << line << "\n" << hdr.out;
        // fbtrace reads each Cryptomatte back as one layer of all its ranks.
        std::string error;
        const auto read = output::exr_format().read_layers(test::read_bytes(file), file, error);
        ASSERT_TRUE(read) << error;
        std::map<std::string, int> components;
        for (const auto& l : *read)
            components[l.label] = l.image.components();
        EXPECT_EQ(components["CryptoObject"], 12);
        EXPECT_EQ(components["CryptoLabel"], 12);
        EXPECT_EQ(read->front().label, "RGBA");
    }
}

// Deep EXR (docs/compositing.md): the Cryptomatte scene's deep samples, read by OpenImageIO's
// deep reader. Flattening them front to back must give the `+rgba` file, each pixel must hold
// one deep sample per object its samples saw (the objects are flat, so one surface each: as
// many as the pixel's Cryptomatte ranks), and each sample must name its object by id and
// label, nearest first.
TEST(Formats, DeepExrFlattensToTheColourAndHoldsOneSamplePerSurface) {
    const std::string script = R"(import sys, numpy
import OpenImageIO as oiio
deep = oiio.ImageBuf(sys.argv[1])
assert deep.deep, 'not deep'
spec = deep.spec()
names = list(spec.channelnames)
assert names == ['R', 'G', 'B', 'A', 'Z', 'ZBack', 'id', 'tag'], names
flat_in = oiio.ImageInput.open(sys.argv[2])
fspec = flat_in.spec()
flat = flat_in.read_image(0, 0, 0, fspec.nchannels, oiio.FLOAT).reshape(-1, fspec.nchannels)
fnames = list(fspec.channelnames)
rgba = [fnames.index(c) for c in 'RGBA']
crypto = [(fnames.index('CryptoObject%02d.%s' % (k // 2, 'RB'[k % 2])),
           fnames.index('CryptoObject%02d.%s' % (k // 2, 'GA'[k % 2]))) for k in range(6)]
bits = flat.view(numpy.uint32)
flattened = oiio.ImageBufAlgo.flatten(deep)
assert not flattened.has_error, flattened.geterror()
fl = flattened.get_pixels(oiio.FLOAT).reshape(-1, flattened.spec().nchannels)
flnames = list(flattened.spec().channelnames)
worst = 0.0
for c in range(4):
    worst = max(worst, float(numpy.max(numpy.abs(fl[:, flnames.index('RGBA'[c])] - flat[:, rgba[c]]))))
dd = deep.deepdata()
labels = {}
bad = []
total = 0
for p in range(spec.width * spec.height):
    n = dd.samples(p)
    total += n >= 2
    ids = {int(bits[p, i]) for i, c in crypto if flat[p, c] > 0}
    if n != len(ids):
        bad.append((p, n, len(ids)))
    last = 0.0
    for k in range(n):
        z, zb = dd.deep_value(p, 4, k), dd.deep_value(p, 5, k)
        assert 0 < z <= zb and z >= last, (p, k, z, zb, last)
        last = zb
        i = numpy.float32(dd.deep_value(p, 6, k)).view(numpy.uint32)
        assert int(i) in ids, (p, k, int(i), ids)
        labels.setdefault(int(i), set()).add(dd.deep_value_uint(p, 7, k))
assert all(len(v) == 1 for v in labels.values()), labels
print(worst, len(bad), total, sorted(min(v) for v in labels.values()))
)";
    for (const char* filter : {"", " --filter gauss 3 3"}) {
        SCOPED_TRACE(filter);
        test::TempDir dir;
        std::string scene = crypto_scene();
        scene.insert(scene.find("  focal 1"), "  output \"deep\" \"exr\" \"deep.exr\"\n");
        test::write_text(dir / "s.mi", scene);
        const auto r =
            test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + filter +
                                  " --quiet --outdir " + test::shell_quote(dir.path().string())));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto py = test::run("timeout 120 /usr/bin/python3 -c " + test::shell_quote(script) +
                                  " " + test::shell_quote((dir / "deep.exr").string()) + " " +
                                  test::shell_quote((dir / "crypto.exr").string()));
        ASSERT_EQ(py.exit_code, 0) << "OpenImageIO Python (python3-openimageio): " << py.err;
        double worst = 1;
        int bad = -1, total = 0;
        ASSERT_EQ(std::sscanf(py.out.c_str(), "%lf %d %d", &worst, &bad, &total), 3) << py.out;
        EXPECT_LT(worst, 1e-5) << py.out;
        EXPECT_EQ(bad, 0) << py.out;
        EXPECT_GT(total, 50) << py.out;  // pixels with two surfaces or more
        EXPECT_NE(py.out.find("[5, 16777216, 16777217]"), std::string::npos) << py.out;
        const auto hdr =
            test::run("timeout 60 exrheader " + test::shell_quote((dir / "deep.exr").string()));
        ASSERT_EQ(hdr.exit_code, 0) << hdr.err;
        for (const char* line :
             {"type (type string): \"deepscanline\"", "    ZBack, 32-bit floating-point",
              "    tag, 32-bit unsigned integer"})
            EXPECT_NE(hdr.out.find(line), std::string::npos) << line << "\n" << hdr.out;
        // fbtrace's reader gives the deep samples back as the deep type.
        std::string error;
        const std::string path = (dir / "deep.exr").string();
        const auto read = output::exr_format().read_layers(test::read_bytes(path), path, error);
        ASSERT_TRUE(read) << error;
        ASSERT_EQ(read->size(), 1u);
        EXPECT_EQ(read->front().image.type, fb::DataTypeId::kDeep);
        EXPECT_EQ(read->front().image.components(), fb::kDeepComponents);
    }
}

// Blender, headless, compositing: the script's first line reads its arguments, then it builds
// nodes into `tree` and ends with kBlenderRender, which writes the Composite node's image.
constexpr std::string_view kBlenderScene = R"(import bpy, sys
args = sys.argv[sys.argv.index('--') + 1:]
scene = bpy.context.scene
scene.render.engine = 'BLENDER_WORKBENCH'
scene.render.resolution_x = scene.render.resolution_y = 40
scene.render.resolution_percentage = 100
scene.view_settings.view_transform = 'Standard'
scene.use_nodes = True
tree = scene.node_tree
for n in list(tree.nodes):
    tree.nodes.remove(n)
composite = tree.nodes.new('CompositorNodeComposite')
composite.use_alpha = True
)";
constexpr std::string_view kBlenderRender = R"(scene.render.image_settings.file_format = 'OPEN_EXR'
scene.render.image_settings.color_depth = '32'
scene.render.image_settings.color_mode = 'RGBA'
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
)";

/// Runs `nodes` (between kBlenderScene and kBlenderRender) in Blender with `args`.
test::RunResult run_blender(const test::TempDir& dir, const std::string& nodes,
                            const std::string& args) {
    const fs::path script = dir / "blender.py";
    test::write_text(script, std::string(kBlenderScene) + nodes + std::string(kBlenderRender));
    return test::run("timeout 300 blender -b --factory-startup --python " +
                     test::shell_quote(script.string()) + " -- " + args + " 2>&1");
}

// Blender's own Cryptomatte node (Debian's blender, 3.4) reads fbtrace's file: with the Image
// source, each layer's matte of one name is that object's exact coverage, the `+fb0` channel
// of the same file (docs/compositing.md).
TEST(Formats, BlendersCryptomatteNodePicksEachObjectsExactCoverage) {
    if (test::run("command -v blender").exit_code != 0) FB_MISSING("blender (apt blender)");
    const std::string nodes = R"(path, layer, name, out = args
crypto = tree.nodes.new('CompositorNodeCryptomatteV2')
crypto.source = 'IMAGE'
crypto.image = bpy.data.images.load(path)
crypto.layer_name = layer
crypto.matte_id = name
tree.links.new(crypto.outputs['Matte'], composite.inputs['Image'])
)";
    const std::string compare = R"(import sys
import OpenImageIO as oiio
def read(path):
    i = oiio.ImageInput.open(path)
    return i.spec(), i.read_image(0, 0, 0, i.spec().nchannels, oiio.FLOAT)
ms, matte = read(sys.argv[1])
cs, crypto = read(sys.argv[2])
want = crypto[:, :, list(cs.channelnames).index('fb0.' + sys.argv[3])]
got = matte[:, :, list(ms.channelnames).index('R')]
print(float(abs(got - want).max()), float(want.sum()))
)";
    test::TempDir dir;
    test::write_text(dir / "s.mi", crypto_scene());
    test::write_text(dir / "compare.py", compare);
    const auto r =
        test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --quiet --outdir " +
                              test::shell_quote(dir.path().string())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    struct Pick {
        const char *layer, *name, *channel;
    };
    for (const Pick& pick :
         {Pick{"CryptoObject", "set::a", "R"}, Pick{"CryptoMaterial", "green", "G"},
          Pick{"CryptoLabel", "tag 5", "B"}}) {
        SCOPED_TRACE(pick.name);
        const std::string out = (dir / (std::string(pick.channel) + ".exr")).string();
        const auto bl =
            run_blender(dir, nodes,
                        test::shell_quote((dir / "crypto.exr").string()) + " " + pick.layer + " " +
                            test::shell_quote(pick.name) + " " + test::shell_quote(out));
        ASSERT_EQ(bl.exit_code, 0) << bl.out;
        const auto py = test::run(
            "timeout 60 /usr/bin/python3 " + test::shell_quote((dir / "compare.py").string()) +
            " " + test::shell_quote(out) + " " + test::shell_quote((dir / "crypto.exr").string()) +
            " " + pick.channel);
        ASSERT_EQ(py.exit_code, 0) << py.err << bl.out;
        double worst = 1, area = 0;
        ASSERT_EQ(std::sscanf(py.out.c_str(), "%lf %lf", &worst, &area), 2) << py.out;
        EXPECT_LT(worst, 1e-6) << py.out;
        EXPECT_GT(area, 20) << py.out;  // pixels' worth of the object
    }
}

// Blender's Image node lists fbtrace's `blender_vector` channels as its Vector pass, the Speed
// input of Vector Blur, with the values as written.
TEST(Formats, BlendersImageNodeReadsTheVectorPass) {
    if (test::run("command -v blender").exit_code != 0) FB_MISSING("blender (apt blender)");
    const std::string nodes = R"(path, out = args
image = tree.nodes.new('CompositorNodeImage')
image.image = bpy.data.images.load(path)
print('passes', [o.name for o in image.outputs])
tree.links.new(image.outputs['Vector'], composite.inputs['Image'])
)";
    const std::string compare = R"(import sys
import OpenImageIO as oiio
def read(path):
    i = oiio.ImageInput.open(path)
    return list(i.spec().channelnames), i.read_image(0, 0, 0, i.spec().nchannels, oiio.FLOAT)
bn, blender = read(sys.argv[1])
fn, ours = read(sys.argv[2])
print(max(float(abs(blender[:, :, bn.index(a)] - ours[:, :, fn.index('Vector.' + b)]).max())
          for a, b in zip('RGBA', 'XYZW')), float(abs(ours[:, :, fn.index('Vector.X')]).max()))
)";
    test::TempDir dir;
    test::write_text(dir / "s.mi", moving_square("instance"));
    test::write_text(dir / "compare.py", compare);
    const auto r =
        test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --quiet --outdir " +
                              test::shell_quote(dir.path().string())));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string out = (dir / "vector.exr").string();
    const auto bl = run_blender(
        dir, nodes, test::shell_quote((dir / "mv.exr").string()) + " " + test::shell_quote(out));
    ASSERT_EQ(bl.exit_code, 0) << bl.out;
    EXPECT_NE(bl.out.find("'Vector'"), std::string::npos) << bl.out;
    const auto py = test::run(
        "timeout 60 /usr/bin/python3 " + test::shell_quote((dir / "compare.py").string()) + " " +
        test::shell_quote(out) + " " + test::shell_quote((dir / "mv.exr").string()));
    ASSERT_EQ(py.exit_code, 0) << py.err << bl.out;
    double worst = 1, largest = 0;
    ASSERT_EQ(std::sscanf(py.out.c_str(), "%lf %lf", &worst, &largest), 2) << py.out;
    EXPECT_EQ(worst, 0.0) << py.out;
    EXPECT_NEAR(largest, 4.0, 1e-2) << py.out;  // the square's 4 pixels of motion
}

// A declaration that cannot hold four float components is an error where it is made.
TEST(Formats, RasterMotionNeedsAFourComponentFloatType) {
    test::TempDir dir;
    std::string s = moving_square("instance");
    s.replace(s.find("\"-rgba_h\""), 9, "\"-rgb\"");
    test::write_text(dir / "s.mi", s);
    const auto r =
        test::run(fbtrace_cmd(test::shell_quote((dir / "s.mi").string()) + " --quiet --outdir " +
                              test::shell_quote(dir.path().string())));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("s.mi:3:3: error: frame buffer 1 holds \"blender_vector\": declare it "
                         "with a 4-component float type (rgba_fp or rgba_h), not \"rgb\""),
              std::string::npos)
        << r.err;
}
}  // namespace
}  // namespace fbtrace
