// The fault tests' child processes, scenes and folder readers.
#include "tests/faults/fault_support.h"

#include <fcntl.h>
#include <linux/capability.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <regex>

#include "tests/e2e/e2e_support.h"
#include "tests/support/test_support.h"

extern char** environ;

namespace fbtrace::test {

namespace fs = std::filesystem;

// plane_scene (tests/e2e/e2e_support.h) with its size and colour replaced.
std::string fault_scene(const std::string& outputs, int width, int height,
                        const std::string& color) {
    std::string text = plane_scene(outputs);
    const auto replace = [&](const std::string& from, const std::string& to) {
        const std::size_t at = text.find(from);
        if (at == std::string::npos) {
            ADD_FAILURE() << "plane_scene no longer holds " << from;
            return;
        }
        text.replace(at, from.size(), to);
    };
    replace("aspect 1.3333333 resolution 16 12",
            "aspect " + std::to_string(static_cast<double>(width) / height) + " resolution " +
                std::to_string(width) + " " + std::to_string(height));
    replace("\"diffuse\" 0.5 0.6 0.7", "\"diffuse\" " + color);
    return text;
}

namespace {

// In the forked child, before exec: only calls that are safe between fork and exec.
[[noreturn]] void become_fbtrace(const Child& child, const char* err, char* const* argv,
                                 char* const* envp) {
    const int fd = open(err, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) dup2(fd, STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null >= 0) dup2(null, STDOUT_FILENO);
    // SIGXFSZ as a shell leaves it: fbtrace itself must ignore it to see EFBIG and report.
    signal(SIGXFSZ, SIG_DFL);
    if (child.file_size != RLIM_INFINITY) {
        const rlimit limit{child.file_size, child.file_size};
        setrlimit(RLIMIT_FSIZE, &limit);
    }
    // Root keeps every capability across exec that its bounding set holds; without
    // CAP_DAC_OVERRIDE a folder's write permission binds it as it binds any user.
    if (child.lose_dac_override && prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0) != 0) {
        const char msg[] = "fault test: cannot drop CAP_DAC_OVERRIDE\n";
        if (write(STDERR_FILENO, msg, sizeof msg - 1) < 0) _exit(120);
        _exit(120);
    }
    execve(argv[0], argv, envp);
    _exit(127);
}

}  // namespace

Running::Running(const Child& child) {
    char name[] = "/tmp/fbtrace-fault-err-XXXXXX";
    const int fd = mkstemp(name);
    if (fd >= 0) close(fd);
    err_ = name;
    // argv and the environment are built before fork: the child only execs.
    std::vector<std::string> args = {(binary_dir() / "fbtrace").string()};
    args.insert(args.end(), child.args.begin(), child.args.end());
    args.push_back("--quiet");
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e)
        if (std::strncmp(*e, "FBTRACE_FAULT=", 14) != 0) env.emplace_back(*e);
    if (!child.fault.empty()) env.push_back("FBTRACE_FAULT=" + child.fault);
    std::vector<char*> argv, envp;
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    for (std::string& e : env)
        envp.push_back(e.data());
    envp.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) become_fbtrace(child, err_.c_str(), argv.data(), envp.data());
    EXPECT_GT(pid_, 0) << "fork: " << std::strerror(errno);
}

Running::~Running() {
    if (pid_ > 0 && !ended_) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
    }
    std::error_code ec;
    fs::remove(err_, ec);
}

bool Running::wait_stopped() {
    if (pid_ <= 0 || ended_) return false;
    if (waitpid(pid_, &status_, WUNTRACED) != pid_) return false;
    if (WIFSTOPPED(status_)) return true;
    ended_ = true;
    return false;
}

void Running::resume() {
    kill(pid_, SIGCONT);
}

Ended Running::wait(const std::function<void()>& on_stop) {
    while (!ended_ && pid_ > 0) {
        if (!wait_stopped()) break;
        if (on_stop) on_stop();
        resume();
    }
    Ended e;
    if (WIFEXITED(status_)) e.exit_code = WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) e.signal = WTERMSIG(status_);
    e.err = read_text(err_);
    return e;
}

Ended run_fbtrace(const Child& child, const std::function<void()>& on_stop) {
    Running r(child);
    return r.wait(on_stop);
}

Files read_files(const fs::path& dir) {
    Files files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename().string().find(".tmp.") == std::string::npos)
            files[e.path().filename().string()] = read_bytes(e.path());
    return files;
}

std::vector<std::string> temporaries(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.starts_with(".") && name.find(".tmp.") != std::string::npos) names.push_back(name);
    }
    return names;
}

std::vector<TracePoint> trace_points(const std::string& err) {
    std::vector<TracePoint> points;
    const std::regex line(R"(fbtrace: fault point (tile|convert|write):([0-9]+) ?(\S*) ?(.*))");
    std::smatch m;
    std::string::const_iterator from = err.begin();
    while (std::regex_search(from, err.end(), m, line)) {
        TracePoint p{m[1], std::stol(m[2]), "", ""};
        if (p.stage == "write") {
            p.step = m[3];
            p.file = fs::path(std::string(m[4])).filename().string();
        }
        points.push_back(p);
        from = m[0].second;
    }
    return points;
}

bool running_as_root() {
    return geteuid() == 0;
}

}  // namespace fbtrace::test
