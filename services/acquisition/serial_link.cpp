#include "services/acquisition/serial_link.hpp"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

namespace tonus::acquisition {
namespace {

void MakeRaw(int fd, const std::string& what) {
  termios t{};
  if (tcgetattr(fd, &t) != 0)
    throw std::runtime_error(what + ": tcgetattr: " + std::strerror(errno));
  cfmakeraw(&t);                    // no echo, no line discipline, 8 data bits
  t.c_cflag &= ~(PARENB | CSTOPB);  // no parity, 1 stop bit
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, B115200);
  cfsetospeed(&t, B115200);
  if (tcsetattr(fd, TCSANOW, &t) != 0)
    throw std::runtime_error(what + ": tcsetattr: " + std::strerror(errno));
}

}  // namespace

int OpenSerial(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw std::runtime_error("cannot open serial port " + path + ": " + std::strerror(errno));
  try {
    MakeRaw(fd, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  tcflush(fd, TCIOFLUSH);
  return fd;
}

bool WriteAll(int fd, const uint8_t* data, std::size_t n, int timeout_ms) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) return false;
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
  }
  return true;
}

long ReadSome(int fd, uint8_t* buf, std::size_t max, int64_t timeout_ns) {
  if (timeout_ns < 0) timeout_ns = 0;
  pollfd p{fd, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000),
              static_cast<long>(timeout_ns % 1'000'000'000)};
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (r == 0) return 0;
  const ssize_t n = ::read(fd, buf, max);
  if (n > 0) return static_cast<long>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  // Hang-up with nothing to read, EOF or EIO: the other side is gone.
  return -1;
}

void OpenPseudoTerminal(int* master, std::string* slave_path) {
  int m = -1, s = -1;
  char name[256] = {};
  if (::openpty(&m, &s, name, nullptr, nullptr) != 0)
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  try {
    MakeRaw(s, name);
  } catch (...) {
    ::close(m);
    ::close(s);
    throw;
  }
  // Keep the slave open here too: otherwise the master reads EIO until a client opens it.
  // (The descriptor is deliberately leaked for the emulator's lifetime.)
  ::fcntl(m, F_SETFL, ::fcntl(m, F_GETFL) | O_NONBLOCK);
  ::fcntl(m, F_SETFD, FD_CLOEXEC);
  ::fcntl(s, F_SETFD, FD_CLOEXEC);
  *master = m;
  *slave_path = name;
}

}  // namespace tonus::acquisition
