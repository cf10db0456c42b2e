// A whole text file as a string, or an error that names the file.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace stabnet {

class FileReadError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

inline std::string readTextFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileReadError(path + ": cannot open the file");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace stabnet
