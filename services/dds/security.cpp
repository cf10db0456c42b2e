#include "services/dds/security.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <utility>

#include "services/dds/participant.h"  // DdsError

namespace stabnet::services::dds {

namespace {
struct SecurityFile {
    const char* name;
    const char* what;
};
const std::vector<SecurityFile>& files() {
    static const std::vector<SecurityFile> f = {
        {"identity_ca.pem", "the CA certificate that signs the services' certificates"},
        {"permissions_ca.pem", "the CA certificate that signs the governance and permissions"},
        {"governance.p7s", "the signed governance document (domain rules)"},
        {"permissions.p7s", "the signed permissions of this identity"},
        {"cert.pem", "this service's certificate"},
        {"key.pem", "this service's private key"},
    };
    return f;
}
}  // namespace

const std::vector<std::string>& securityFileNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const auto& f : files()) n.emplace_back(f.name);
        return n;
    }();
    return names;
}

void applySecurity(const std::string& dir, eprosima::fastdds::dds::DomainParticipantQos& qos) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path root = fs::absolute(dir, ec);
    if (ec || !fs::is_directory(root, ec))
        throw DdsError("--security " + dir + ": not a directory (make one with scripts/make-security.sh)");
    std::string missing;
    for (const auto& f : files()) {
        const fs::path p = root / f.name;
        if (!fs::is_regular_file(p, ec))
            missing += "\n  " + p.string() + ": missing (" + f.what + ")";
        else if (::access(p.c_str(), R_OK) != 0)
            missing += "\n  " + p.string() + ": not readable by this user (" + f.what + ")";
    }
    if (!missing.empty())
        throw DdsError("--security " + dir + ": the directory lacks what DDS Security needs:" + missing +
                       "\n(scripts/make-security.sh writes one directory per service identity)");
    const auto uri = [&](const char* name) { return "file://" + (root / name).string(); };
    auto& props = qos.properties().properties();
    const std::vector<std::pair<std::string, std::string>> set = {
        {"dds.sec.auth.plugin", "builtin.PKI-DH"},
        {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri("identity_ca.pem")},
        {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri("cert.pem")},
        {"dds.sec.auth.builtin.PKI-DH.private_key", uri("key.pem")},
        {"dds.sec.access.plugin", "builtin.Access-Permissions"},
        {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri("permissions_ca.pem")},
        {"dds.sec.access.builtin.Access-Permissions.governance", uri("governance.p7s")},
        {"dds.sec.access.builtin.Access-Permissions.permissions", uri("permissions.p7s")},
        {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
    };
    for (const auto& [name, value] : set) props.emplace_back(name, value);
}

void refuseSecurityInProcess(const std::string& dir, const std::string& who) {
    if (dir.empty()) return;
    throw std::invalid_argument("--security " + dir + ": --mode embedded runs " + who +
                                " in this process, with nothing on the network to protect; use --mode external");
}

}  // namespace stabnet::services::dds
