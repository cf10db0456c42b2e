#!/usr/bin/env bash
# Makes what stabnet's secure mode needs (DDS Security, Fast DDS's built-in
# plugins; docs/DEPLOY.md "Secure mode"): a certificate authority, a signed
# governance document, and one directory per service identity with its
# certificate, key and signed permissions.
#
#   scripts/make-security.sh [--days N] [--domains MIN-MAX] OUT NAME:ROLE...
#
# ROLE says what the identity may publish (every role may read stabnet's
# topics, all of them encrypted; what is not listed is denied):
#   plant         plant states and records, run results, its status
#   stabilizer    stabilizer outputs and events, models, training logs, its status
#   orchestrator  run commands, training jobs, models
#   observer      nothing: reads only (a recorder, a dashboard)
# The CA is made once, in OUT/ca (its key: OUT/ca/ca.key, keep it off the
# service hosts); a later call with the same OUT adds identities signed by
# the same CA. Each service gets OUT/NAME, passed as `--security OUT/NAME`;
# copy that directory (and only it) to the service's host.
#
# Governance: on the given domains (default 0-232) only authenticated
# participants join; discovery, liveliness and every topic's metadata and
# data are encrypted (AES-GCM), and reading and writing are access
# controlled by the permissions.
set -euo pipefail
DAYS=825
DOMAINS=0-232
usage() { sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case $1 in
    --days) DAYS=$2; shift 2 ;;
    --domains) DOMAINS=$2; shift 2 ;;
    -h|--help) usage ;;
    --) shift; break ;;
    -*) echo "make-security.sh: unknown option $1" >&2; usage ;;
    *) break ;;
  esac
done
[ $# -ge 2 ] || usage
OUT=$1
shift
if ! command -v openssl > /dev/null; then
  echo "make-security.sh: openssl is not installed (Debian: apt-get install openssl)" >&2
  exit 1
fi
case $DAYS in ''|*[!0-9]*) echo "make-security.sh: --days must be a whole number of days, got '$DAYS'" >&2; exit 2 ;; esac
DOMAIN_MIN=${DOMAINS%-*}
DOMAIN_MAX=${DOMAINS#*-}
for d in "$DOMAIN_MIN" "$DOMAIN_MAX"; do
  case $d in ''|*[!0-9]*) echo "make-security.sh: --domains must be MIN-MAX (e.g. 0-232), got '$DOMAINS'" >&2; exit 2 ;; esac
done
for id in "$@"; do
  name=${id%%:*}
  role=${id#*:}
  case $name in ''|*[!A-Za-z0-9_.-]*)
    echo "make-security.sh: '$id': the name must be letters, digits, '_', '.' or '-'" >&2; exit 2 ;; esac
  case $role in plant|stabilizer|orchestrator|observer) ;;
    *) echo "make-security.sh: '$id': unknown role '$role' (plant, stabilizer, orchestrator, observer)" >&2; exit 2 ;;
  esac
  [ "$name" != ca ] || { echo "make-security.sh: 'ca' is the CA's own directory, not a service name" >&2; exit 2; }
done

umask 077  # keys and identity directories for this user only
mkdir -p "$OUT/ca"
CA="$OUT/ca"
if [ ! -f "$CA/ca.pem" ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out "$CA/ca.key" 2> /dev/null
  openssl req -new -x509 -key "$CA/ca.key" -out "$CA/ca.pem" -days "$DAYS" -sha256 \
    -subj "/O=stabnet/CN=stabnet certificate authority" \
    -addext basicConstraints=critical,CA:TRUE -addext keyUsage=critical,keyCertSign,cRLSign,digitalSignature 2> /dev/null
  echo "made the CA: $CA/ca.pem (its key $CA/ca.key stays here)"
fi

# Governance, signed once per CA.
if [ ! -f "$CA/governance.p7s" ]; then
  cat > "$CA/governance.xml" <<EOF
<?xml version="1.0" encoding="utf-8"?>
<!-- stabnet secure mode (scripts/make-security.sh): only authenticated
     participants join; discovery, liveliness and every topic are encrypted. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  openssl smime -sign -in "$CA/governance.xml" -text -out "$CA/governance.p7s" -signer "$CA/ca.pem" -inkey "$CA/ca.key"
fi

topics_of() {
  case $1 in
    plant) echo "plant_state plant_record run_result service_status service_heartbeat" ;;
    stabilizer) echo "stabilizer_output stabilizer_event training_log model_parameters service_status service_heartbeat" ;;
    orchestrator) echo "run_control training_job model_parameters" ;;
    observer) echo "" ;;
  esac
}

not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)  # a day of clock skew between hosts
not_after=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)
for id in "$@"; do
  name=${id%%:*}
  role=${id#*:}
  dir="$OUT/$name"
  mkdir -p "$dir"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2> /dev/null
  openssl req -new -key "$dir/key.pem" -out "$dir/cert.csr" -subj "/O=stabnet/OU=$role/CN=$name" 2> /dev/null
  openssl x509 -req -in "$dir/cert.csr" -CA "$CA/ca.pem" -CAkey "$CA/ca.key" -CAcreateserial -out "$dir/cert.pem" \
    -days "$DAYS" -sha256 2> /dev/null
  rm -f "$dir/cert.csr"
  # Fast DDS matches the grant's subject against the certificate's subject
  # written as RFC 2253 (e.g. "CN=plant,OU=plant,O=stabnet").
  subject=$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  publish=""
  for t in $(topics_of "$role"); do publish+="<topic>stabnet/$t</topic>"; done
  {
    echo '<?xml version="1.0" encoding="utf-8"?>'
    echo "<!-- stabnet secure mode: what '$name' (role $role) may do. Made by scripts/make-security.sh. -->"
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"$name\">"
    echo "      <subject_name>$subject</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    echo '      <allow_rule>'
    echo "        <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>"
    if [ -n "$publish" ]; then
      echo "        <publish><topics>$publish</topics><partitions><partition>*</partition></partitions></publish>"
    fi
    echo '        <subscribe><topics><topic>stabnet/*</topic></topics><partitions><partition>*</partition></partitions></subscribe>'
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } > "$dir/permissions.xml"
  openssl smime -sign -in "$dir/permissions.xml" -text -out "$dir/permissions.p7s" -signer "$CA/ca.pem" -inkey "$CA/ca.key"
  cp "$CA/ca.pem" "$dir/identity_ca.pem"
  cp "$CA/ca.pem" "$dir/permissions_ca.pem"
  cp "$CA/governance.p7s" "$dir/governance.p7s"
  echo "made $dir (role $role: $subject)"
done
