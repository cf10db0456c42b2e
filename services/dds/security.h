// DDS Security for a stabnet service: Fast DDS's built-in plugins
// (authentication PKI-DH, access control Access-Permissions, cryptography
// AES-GCM-GMAC), configured from one directory per service identity, as
// scripts/make-security.sh writes it (docs/DEPLOY.md "Secure mode"):
//
//   identity_ca.pem    the CA that signs every service's certificate
//   permissions_ca.pem the CA that signs the governance and permissions
//   governance.p7s     domain rules: who may join, what is encrypted (signed)
//   permissions.p7s    what this identity may publish and read (signed)
//   cert.pem, key.pem  this service's certificate and private key
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>
#include <vector>

namespace stabnet::services::dds {

// The files a security directory must hold, in the order above.
const std::vector<std::string>& securityFileNames();

// Sets the security plugins' properties on `qos` from `dir`. Throws DdsError
// naming the directory and every missing or unreadable file (and what it is
// for) before any participant is made.
void applySecurity(const std::string& dir, eprosima::fastdds::dds::DomainParticipantQos& qos);

// For --mode embedded, whose services all run in `who`'s process with
// nothing on the network to protect: throws std::invalid_argument naming
// the option when a security directory was given anyway.
void refuseSecurityInProcess(const std::string& dir, const std::string& who);

}  // namespace stabnet::services::dds
