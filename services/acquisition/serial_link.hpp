#pragma once
// Byte links for BGAPI: the BLED112's serial port (termios raw 8N1; the CDC-ACM dongle ignores
// the baud rate, 115200 is set for adapters that do not), and the emulator's pseudo-terminal.
#include <cstddef>
#include <cstdint>
#include <string>

namespace tonus::acquisition {

// Opens `path` read/write, non-blocking, raw 8N1 115200, no flow control. Throws
// std::runtime_error naming the path and errno text.
int OpenSerial(const std::string& path);

// Writes all bytes (retrying on EAGAIN/EINTR for up to timeout_ms); false on error or timeout.
bool WriteAll(int fd, const uint8_t* data, std::size_t n, int timeout_ms = 1000);

// Waits up to timeout_ns for input and reads what is there: > 0 bytes read, 0 nothing within
// the timeout, -1 the link is gone (EOF, EIO: the dongle was unplugged or the emulator exited).
long ReadSome(int fd, uint8_t* buf, std::size_t max, int64_t timeout_ns);

// A pseudo-terminal in raw mode: *master for the emulator, the slave's path for clients (a
// symlink to it is what `tonus-myo-emulator --link PATH` creates). Throws on failure.
void OpenPseudoTerminal(int* master, std::string* slave_path);

}  // namespace tonus::acquisition
