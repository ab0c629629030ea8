/* A freestanding program: no libc, no crt. It provides the few symbols the
 * compiler may call (memcpy & co), makes raw Linux x86-64 syscalls, and calls
 * into the no_std Rust staticlib. Built with -nostdlib -ffreestanding. */
typedef unsigned long size_t;

long d3po_proof_run(unsigned char *out, size_t cap);

void *memcpy(void *dst, const void *src, size_t n) {
    unsigned char *d = dst;
    const unsigned char *s = src;
    while (n--) *d++ = *s++;
    return dst;
}
void *memmove(void *dst, const void *src, size_t n) {
    unsigned char *d = dst;
    const unsigned char *s = src;
    if (d < s) {
        while (n--) *d++ = *s++;
    } else {
        while (n--) d[n] = s[n];
    }
    return dst;
}
void *memset(void *dst, int c, size_t n) {
    unsigned char *d = dst;
    while (n--) *d++ = (unsigned char)c;
    return dst;
}
int memcmp(const void *a, const void *b, size_t n) {
    const unsigned char *x = a, *y = b;
    for (; n; n--, x++, y++)
        if (*x != *y) return *x - *y;
    return 0;
}
int bcmp(const void *a, const void *b, size_t n) { return memcmp(a, b, n); }

static long sys_write(long fd, const void *buf, size_t n) {
    long ret;
    __asm__ volatile("syscall" : "=a"(ret) : "a"(1L), "D"(fd), "S"(buf), "d"(n) : "rcx", "r11", "memory");
    return ret;
}

static unsigned char text[4096];

int proof_main(void) {
    long n = d3po_proof_run(text, sizeof text);
    if (n < 0) {
        sys_write(2, text, (size_t)-n);
        return 1;
    }
    sys_write(1, text, (size_t)n);
    return 0;
}

__attribute__((naked, noreturn)) void _start(void) {
    __asm__ volatile(
        "xor %ebp, %ebp\n"
        "and $-16, %rsp\n"
        "call proof_main\n"
        "mov %eax, %edi\n"
        "mov $60, %eax\n"
        "syscall\n");
}
