// Fault injection for the safety tests, loaded with LD_PRELOAD into the gltf-retime process. Each fault
// is switched on by an environment variable:
//   RETIME_FAULT_KILL_BEFORE_RENAME=N  SIGKILL instead of performing the N-th rename(2) or renameat(2)
//   RETIME_FAULT_KILL_AFTER_RENAME=N   SIGKILL right after the N-th rename(2) or renameat(2)
//   RETIME_FAULT_ENOSPC_PATH=TEXT      write(2)/writev(2) to a file whose path contains TEXT fail with
//   RETIME_FAULT_ENOSPC_AFTER=BYTES    ENOSPC once BYTES (default 0) have been written to such files
//   RETIME_FAULT_SIGNAL_ON_WRITE=N:SIG raise SIG at the N-th write to a temporary (".tmp") file
//   RETIME_FAULT_SHORT_WRITES=N        write(2)/writev(2) to a temporary (".tmp") file write at most N bytes
//                                      a call (as a signal or a nearly full disk may cut a write short)
//   RETIME_FAULT_TRUNCATE_ON_WRITE=PATH at the first write to a temporary (".tmp") file, truncate PATH to
//                                      a tenth of its size (a mapped input shrinking mid-run)
//   RETIME_FAULT_TRUNCATE_ON_READ=TEXT the first read(2) or mmap(2) of a file whose path contains TEXT
//                                      truncates that file to half its size (after mapping it)
//   RETIME_FAULT_TRUNCATE_ON_PREAD=TEXT the same at the first pread(2) of such a file (before reading),
//   RETIME_FAULT_PREAD_NUMBER=N          or at its N-th pread (a later pass reading the file again)
//   RETIME_FAULT_SYMLINK_TEMP=PATH     just before the first openat(2) that creates a ".tmp" file, plant a
//                                      symlink to PATH under that very name (an attacker who guessed it)
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <stdarg.h>
#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

static atomic_int renames, tmpWrites, truncated;
static atomic_long enospcBytes;

static long envLong(const char* name, long dflt) {
    const char* v = getenv(name);
    return v && *v ? atol(v) : dflt;
}

static int fdPathContains(int fd, const char* text) {
    char link[64], target[4096];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t n = readlink(link, target, sizeof target - 1);
    if (n <= 0) return 0;
    target[n] = 0;
    return strstr(target, text) != NULL;
}

static int fdPath(int fd, char* out, size_t size) {
    char link[64];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t n = readlink(link, out, size - 1);
    if (n <= 0) return 0;
    out[n] = 0;
    return 1;
}

int rename(const char* from, const char* to) {
    static int (*real)(const char*, const char*);
    if (!real) real = (int (*)(const char*, const char*))dlsym(RTLD_NEXT, "rename");
    int n = atomic_fetch_add(&renames, 1) + 1;
    if (envLong("RETIME_FAULT_KILL_BEFORE_RENAME", 0) == n) raise(SIGKILL);
    int r = real(from, to);
    if (envLong("RETIME_FAULT_KILL_AFTER_RENAME", 0) == n) raise(SIGKILL);
    return r;
}

int renameat(int fromDir, const char* from, int toDir, const char* to) {
    static int (*real)(int, const char*, int, const char*);
    if (!real) real = (int (*)(int, const char*, int, const char*))dlsym(RTLD_NEXT, "renameat");
    int n = atomic_fetch_add(&renames, 1) + 1;
    if (envLong("RETIME_FAULT_KILL_BEFORE_RENAME", 0) == n) raise(SIGKILL);
    int r = real(fromDir, from, toDir, to);
    if (envLong("RETIME_FAULT_KILL_AFTER_RENAME", 0) == n) raise(SIGKILL);
    return r;
}

int openat(int dir, const char* path, int flags, ...) {
    static int (*real)(int, const char*, int, ...);
    static atomic_int planted;
    if (!real) real = (int (*)(int, const char*, int, ...))dlsym(RTLD_NEXT, "openat");
    mode_t mode = 0;
    if (flags & (O_CREAT | O_TMPFILE)) {
        va_list ap;
        va_start(ap, flags);
        mode = (mode_t)va_arg(ap, int);
        va_end(ap);
    }
    const char* target = getenv("RETIME_FAULT_SYMLINK_TEMP");
    size_t n = strlen(path);
    if (target && *target && (flags & O_CREAT) && n > 4 && strcmp(path + n - 4, ".tmp") == 0 &&
        !atomic_exchange(&planted, 1))
        symlinkat(target, dir, path);
    return real(dir, path, flags, mode);
}

// 1 when this write must fail with ENOSPC; raises the configured signal at the chosen write.
static atomic_int shrunk;

static int writeFault(int fd, size_t size) {
    const char* shrink = getenv("RETIME_FAULT_TRUNCATE_ON_WRITE");
    if (shrink && *shrink && !atomic_load(&shrunk) && fdPathContains(fd, ".tmp")) {
        struct stat st;
        atomic_store(&shrunk, 1);
        if (stat(shrink, &st) == 0) truncate(shrink, st.st_size / 10);
    }
    const char* sig = getenv("RETIME_FAULT_SIGNAL_ON_WRITE");
    if (sig && *sig && fdPathContains(fd, ".tmp")) {
        int at = atoi(sig), signo = 0;
        const char* colon = strchr(sig, ':');
        if (colon) signo = atoi(colon + 1);
        if (atomic_fetch_add(&tmpWrites, 1) + 1 == at && signo) raise(signo);
    }
    const char* full = getenv("RETIME_FAULT_ENOSPC_PATH");
    if (full && *full && fdPathContains(fd, full)) {
        long budget = envLong("RETIME_FAULT_ENOSPC_AFTER", 0);
        if (atomic_fetch_add(&enospcBytes, (long)size) + (long)size > budget) return 1;
    }
    return 0;
}

// RETIME_FAULT_SHORT_WRITES's limit for a write to `fd` (0: none).
static size_t shortWriteLimit(int fd) {
    const long n = envLong("RETIME_FAULT_SHORT_WRITES", 0);
    return n > 0 && fd > 2 && fdPathContains(fd, ".tmp") ? (size_t)n : 0;
}

ssize_t write(int fd, const void* buf, size_t size) {
    static ssize_t (*real)(int, const void*, size_t);
    if (!real) real = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
    if (fd > 2 && writeFault(fd, size)) {
        errno = ENOSPC;
        return -1;
    }
    const size_t limit = shortWriteLimit(fd);
    if (limit && size > limit) size = limit;
    return real(fd, buf, size);
}

ssize_t writev(int fd, const struct iovec* iov, int count) {
    static ssize_t (*real)(int, const struct iovec*, int);
    if (!real) real = (ssize_t(*)(int, const struct iovec*, int))dlsym(RTLD_NEXT, "writev");
    size_t size = 0;
    for (int i = 0; i < count; ++i) size += iov[i].iov_len;
    if (fd > 2 && writeFault(fd, size)) {
        errno = ENOSPC;
        return -1;
    }
    const size_t limit = shortWriteLimit(fd);
    if (limit && size > limit && count > 0) {
        // the first `limit` bytes of the list, the last element cut
        struct iovec cut[64];
        int n = 0;
        for (size_t left = limit; n < count && n < 64 && left; ++n) {
            cut[n] = iov[n];
            if (cut[n].iov_len > left) cut[n].iov_len = left;
            left -= cut[n].iov_len;
        }
        return real(fd, cut, n);
    }
    return real(fd, iov, count);
}

// Truncates the file behind `fd` to half its size, once per process, if its path contains the text the
// environment variable `name` holds.
static void truncateOnce(int fd, const char* name) {
    const char* text = getenv(name);
    char path[4096];
    if (text && *text && fd > 2 && !atomic_load(&truncated) && fdPath(fd, path, sizeof path) && strstr(path, text)) {
        struct stat st;
        if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 1) {
            atomic_store(&truncated, 1);
            truncate(path, st.st_size / 2);
        }
    }
}

ssize_t read(int fd, void* buf, size_t size) {
    static ssize_t (*real)(int, void*, size_t);
    if (!real) real = (ssize_t(*)(int, void*, size_t))dlsym(RTLD_NEXT, "read");
    truncateOnce(fd, "RETIME_FAULT_TRUNCATE_ON_READ");
    return real(fd, buf, size);
}

ssize_t pread64(int fd, void* buf, size_t size, off_t offset) {
    static ssize_t (*real)(int, void*, size_t, off_t);
    if (!real) real = (ssize_t(*)(int, void*, size_t, off_t))dlsym(RTLD_NEXT, "pread64");
    static atomic_long preads;
    const char* text = getenv("RETIME_FAULT_TRUNCATE_ON_PREAD");
    if (text && *text && fd > 2 && fdPathContains(fd, text) &&
        atomic_fetch_add(&preads, 1) + 1 >= envLong("RETIME_FAULT_PREAD_NUMBER", 1))
        truncateOnce(fd, "RETIME_FAULT_TRUNCATE_ON_PREAD");
    return real(fd, buf, size, offset);
}

ssize_t pread(int fd, void* buf, size_t size, off_t offset) { return pread64(fd, buf, size, offset); }

void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
    static void* (*real)(void*, size_t, int, int, int, off_t);
    if (!real) real = (void* (*)(void*, size_t, int, int, int, off_t))dlsym(RTLD_NEXT, "mmap");
    void* p = real(addr, length, prot, flags, fd, offset);
    if (p != MAP_FAILED) truncateOnce(fd, "RETIME_FAULT_TRUNCATE_ON_READ");
    return p;
}
