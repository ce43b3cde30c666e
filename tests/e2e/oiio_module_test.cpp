// libfbtrace_oiio.so, loaded only when an OpenImageIO-backed format is written or read: the
// executables do not link OpenImageIO, a render or tool run on hand-written formats never maps
// it (the dynamic loader's own log, LD_DEBUG=files, lists every object a process loads, dlopen
// included), an exr render does, and a module that cannot be loaded is an error naming the
// format and the module.
#include <gtest/gtest.h>

#include <string>

#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

std::string tool(const std::string& name) {
    return test::shell_quote((test::binary_dir() / name).string());
}

bool maps_oiio(const test::RunResult& r) {
    return r.err.find("libOpenImageIO") != std::string::npos;
}

bool maps_module(const test::RunResult& r) {
    return r.err.find("libfbtrace_oiio.so") != std::string::npos;
}

TEST(OiioModule, NoExecutableLinksOpenImageIo) {
    for (const char* name : {"fbtrace", "fbinfo", "fbdiff", "fbconvert", "fbsheet"}) {
        const auto r = test::run("ldd " + tool(name));
        ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
        EXPECT_EQ(r.out.find("OpenImageIO"), std::string::npos) << name << ":\n" << r.out;
    }
    EXPECT_TRUE(fs::exists(test::binary_dir() / "libfbtrace_oiio.so"));
}

TEST(OiioModule, HandWrittenFormatsNeverMapItAndExrDoes) {
    test::TempDir dir;
    test::write_text(dir / "ct.mi", test::plane_scene("  output \"rgba\" \"ct\" \"a.ct\"\n"
                                                      "  output \"z\" \"zt\" \"a.zt\"\n"));
    test::write_text(dir / "exr.mi", test::plane_scene("  output \"rgba\" \"exr\" \"a.exr\"\n"));
    auto r = test::render(dir / "ct.mi", dir.path(), "", "LD_DEBUG=files");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_NE(r.err.find("libembree3"), std::string::npos) << "no loader log:\n" << r.err;
    EXPECT_FALSE(maps_oiio(r)) << r.err;
    EXPECT_FALSE(maps_module(r)) << r.err;
    for (const std::string& cmd :
         {tool("fbinfo") + " " + test::shell_quote((dir / "a.ct").string()),
          tool("fbdiff") + " " + test::shell_quote((dir / "a.ct").string()) + " " +
              test::shell_quote((dir / "a.ct").string()),
          tool("fbtrace") + " --list-formats"}) {
        r = test::run("LD_DEBUG=files " + cmd);
        EXPECT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
        EXPECT_FALSE(maps_oiio(r) || maps_module(r)) << cmd << ":\n" << r.err;
    }
    r = test::render(dir / "exr.mi", dir.path(), "", "LD_DEBUG=files");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(maps_module(r)) << r.err;
    EXPECT_TRUE(maps_oiio(r)) << r.err;
    r = test::run("LD_DEBUG=files " + tool("fbinfo") + " " +
                  test::shell_quote((dir / "a.exr").string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(maps_module(r) && maps_oiio(r)) << r.err;
}

TEST(OiioModule, AMissingModuleFailsTheStatementNamingFormatAndModule) {
    test::TempDir dir;
    const std::string missing = (dir / "gone/libfbtrace_oiio.so").string();
    const std::string env = "FBTRACE_OIIO_MODULE=" + test::shell_quote(missing);
    for (const std::string fmt : {"exr", "png"}) {
        SCOPED_TRACE(fmt);
        test::write_text(dir / "s.mi", test::plane_scene("  output \"rgba\" \"ct\" \"a.ct\"\n"
                                                         "  output \"rgba\" \"" +
                                                         fmt + "\" \"a." + fmt + "\"\n"));
        const auto r = test::render(dir / "s.mi", dir.path(), "", env);
        EXPECT_EQ(r.exit_code, 1) << r.err;
        EXPECT_NE(r.err.find("format \"" + fmt + "\" needs OpenImageIO"), std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("cannot open shared object file"), std::string::npos) << r.err;
        EXPECT_TRUE(fs::exists(dir / "a.ct"));  // the other statements still run
        EXPECT_FALSE(fs::exists(dir / ("a." + fmt)));
    }
    // A png written with the module, read without it.
    test::write_text(dir / "p.mi", test::plane_scene("  output \"rgba\" \"png\" \"p.png\"\n"));
    ASSERT_EQ(test::render(dir / "p.mi", dir.path()).exit_code, 0);
    const auto r =
        test::run(env + " " + tool("fbinfo") + " " + test::shell_quote((dir / "p.png").string()));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("p.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("format \"png\" needs OpenImageIO"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
}

TEST(OiioModule, ListFormatsShowsWhichFormatsNeedIt) {
    const auto r = test::run(tool("fbtrace") + " --list-formats");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::size_t column = r.out.find("compress  oiio  description") + 10;
    ASSERT_LT(column, r.out.find('\n')) << r.out;
    EXPECT_NE(r.out.find("libfbtrace_oiio.so"), std::string::npos) << r.out;
    for (const output::FormatDesc& f : output::formats()) {
        const std::string want = output::oiio_use(f) == output::OiioUse::kAll     ? "yes"
                                 : output::oiio_use(f) == output::OiioUse::kReads ? "read"
                                                                                  : "--";
        std::string row = "\n";
        row += f.keyword;
        row += ' ';
        const std::size_t at = r.out.find(row);
        ASSERT_NE(at, std::string::npos) << f.keyword;
        EXPECT_EQ(r.out.substr(at + 1 + column, want.size() + 1), want + ' ') << f.keyword;
    }
}

}  // namespace
}  // namespace fbtrace
