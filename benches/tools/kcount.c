// Count the instructions executed inside every call of one function of a program, natively, by
// ptrace single-stepping from the function's entry to its return (valgrind cannot run AVX-512,
// and this machine's hypervisor exposes no hardware counters). Deterministic for a fixed
// workload. With KCOUNT_HIST=file, writes "offset count" per instruction of the executable.
// With KCOUNT_LIB=name, the function is in the shared library whose path contains `name` (the
// extension module of a Python process): the breakpoint goes in when the program first raises
// SIGUSR2 (after it has loaded the library; kcount swallows the signal), and offsets are the
// library's.
// Build: cc -O2 -o kcount kcount.c. Usage: kcount <hex offset of the function> <program> [args]
// (benches/tools/instructions.py drives it).
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <signal.h>
#include <errno.h>
#include <sys/ptrace.h>
#include <sys/wait.h>
#include <sys/user.h>

static unsigned long exe_base(pid_t pid, const char *prog) {
    char path[64], line[512];
    snprintf(path, sizeof path, "/proc/%d/maps", pid);
    FILE *f = fopen(path, "r");
    unsigned long lo = 0;
    while (fgets(line, sizeof line, f)) {
        unsigned long a, b, off;
        char perm[8];
        if (sscanf(line, "%lx-%lx %7s %lx", &a, &b, perm, &off) == 4 && strstr(line, prog) && off == 0) {
            lo = a;
            break;
        }
    }
    fclose(f);
    return lo;
}

int main(int argc, char **argv) {
    unsigned long sym = strtoul(argv[1], 0, 16);
    pid_t child = fork();
    if (child == 0) {
        ptrace(PTRACE_TRACEME, 0, 0, 0);
        execvp(argv[2], argv + 2);
        _exit(127);
    }
    int st;
    waitpid(child, &st, 0); // stopped at exec
    ptrace(PTRACE_SETOPTIONS, child, 0, PTRACE_O_TRACECLONE | PTRACE_O_EXITKILL);
    const char *lib = getenv("KCOUNT_LIB");
    const char *name = lib ? lib : strrchr(argv[2], '/') ? strrchr(argv[2], '/') + 1 : argv[2];
    unsigned long addr = 0;
    long orig = 0;
    int armed = 0;
    if (!lib) {
        addr = exe_base(child, name) + sym;
        orig = ptrace(PTRACE_PEEKTEXT, child, addr, 0);
        ptrace(PTRACE_POKETEXT, child, addr, (orig & ~0xffL) | 0xcc);
        armed = 1;
    }
    ptrace(PTRACE_CONT, child, 0, 0);
    unsigned long long n = 0, calls = 0;
    unsigned long base = addr - sym, span = 1UL << 24;
    unsigned *hist = calloc(span, sizeof *hist);
    int live = 1;
    pid_t stepping = 0;
    unsigned long ret = 0, entry_sp = 0;
    while (live > 0) {
        pid_t p = waitpid(-1, &st, __WALL);
        if (p < 0) { if (errno == EINTR) continue; break; }
        if (WIFEXITED(st) || WIFSIGNALED(st)) { live--; continue; }
        int sig = WSTOPSIG(st), ev = st >> 16;
        if (ev == PTRACE_EVENT_CLONE) { live++; ptrace(PTRACE_CONT, p, 0, 0); continue; }
        if (sig == SIGSTOP) { ptrace(PTRACE_CONT, p, 0, 0); continue; }
        if (sig == SIGUSR2 && !armed) {
            // the program's signal that the library is loaded (suppressed: it never sees it)
            addr = exe_base(p, name) + sym;
            orig = ptrace(PTRACE_PEEKTEXT, p, addr, 0);
            ptrace(PTRACE_POKETEXT, p, addr, (orig & ~0xffL) | 0xcc);
            base = addr - sym;
            armed = 1;
            ptrace(PTRACE_CONT, p, 0, 0);
            continue;
        }
        if (sig != SIGTRAP) { ptrace(p == stepping ? PTRACE_SINGLESTEP : PTRACE_CONT, p, 0, sig); continue; }
        struct user_regs_struct r;
        ptrace(PTRACE_GETREGS, p, 0, &r);
        if (p == stepping) {
            n++;
            if (r.rip - base < span) hist[r.rip - base]++;
            if (r.rip == ret && r.rsp > entry_sp) {
                stepping = 0;
                ptrace(PTRACE_POKETEXT, p, addr, (orig & ~0xffL) | 0xcc);
                ptrace(PTRACE_CONT, p, 0, 0);
            } else {
                ptrace(PTRACE_SINGLESTEP, p, 0, 0);
            }
            continue;
        }
        if (r.rip - 1 == addr && stepping == 0) {
            calls++;
            ptrace(PTRACE_POKETEXT, p, addr, orig);
            r.rip = addr;
            ptrace(PTRACE_SETREGS, p, 0, &r);
            entry_sp = r.rsp;
            ret = ptrace(PTRACE_PEEKDATA, p, r.rsp, 0);
            stepping = p;
            ptrace(PTRACE_SINGLESTEP, p, 0, 0);
            continue;
        }
        ptrace(PTRACE_CONT, p, 0, 0);
    }
    const char *out = getenv("KCOUNT_HIST");
    if (out) { FILE *f = fopen(out, "w"); for (unsigned long i = 0; i < span; i++) if (hist[i]) fprintf(f, "%lx %u\n", i, hist[i]); fclose(f); }
    fprintf(stderr, "kcount: %llu instructions in %llu calls\n", n, calls);
    return 0;
}
