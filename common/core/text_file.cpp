#include "core/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "core/csv.hpp"

namespace tonus::core {
namespace {

std::string Reason(int error) { return "cannot open (" + std::string(std::strerror(error)) + ")"; }

}  // namespace

std::optional<std::string> WhyUnreadable(const std::string& path) {
  if (path.empty()) return std::string("cannot open (empty path)");
  // open(2) rather than std::ifstream: it reports errno reliably, and fstat tells a directory.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Reason(errno);
  struct stat info {};
  const bool is_dir = ::fstat(fd, &info) == 0 && S_ISDIR(info.st_mode);
  ::close(fd);
  if (is_dir) return Reason(EISDIR);
  return std::nullopt;
}

std::string CannotOpenMessage(const std::string& path, const std::string& why) {
  return path + ": " + why;
}

void RequireReadable(const std::string& path) {
  if (auto why = WhyUnreadable(path)) throw InputError(path, 0, "", *why);
}

std::ifstream OpenForReading(const std::string& path) {
  RequireReadable(path);
  std::ifstream in(path, std::ios::binary);
  // Only a race (file removed or its permissions changed in between) gets here.
  if (!in) throw InputError(path, 0, "", Reason(errno ? errno : EIO));
  return in;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in = OpenForReading(path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw InputError(path, 0, "", "read failed (" + std::string(std::strerror(EIO)) + ")");
  return text.str();
}

}  // namespace tonus::core
