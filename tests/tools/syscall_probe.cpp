// A binary the syscall audit must reject: accept4 reached 32-bit ARM only in Linux 2.6.36, and
// glibc has no fallback for it. Proves the audit can fail (tests/CMakeLists.txt).
#include <sys/socket.h>

#include <cstdio>

int main() {
  const int fd = ::accept4(-1, nullptr, nullptr, SOCK_CLOEXEC);
  std::printf("accept4 -> %d\n", fd);
  return 0;
}
