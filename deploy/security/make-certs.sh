#!/usr/bin/env bash
# DDS Security material for a fleet (Fast DDS builtin plugins PKI-DH, Access-Permissions,
# AES-GCM-GMAC): a CA, one certificate and key per role (learner, actor, monitor), and the
# governance and permissions documents signed by the CA:
#   learner: publishes weights, status (and its status for the actors), metrics; reads trajectories, status, metrics
#   actor:   publishes trajectories, status, metrics; reads weights, the learner's status, metrics
#   monitor: reads status and metrics only; publishes nothing
# Every domain 0..232: unauthenticated participants refused, join and topic access control on,
# discovery, liveliness and data encrypted (AES-GCM).
# Usage: deploy/security/make-certs.sh [OUT_DIR] [--intruder]
#   OUT_DIR default deploy/security/out; --intruder also makes a certificate from a second,
#   untrusted CA (for the tests: a participant without a valid certificate).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/out}
[[ "${1:-}" == --intruder ]] && out=$here/out
intruder=0
for a in "$@"; do [[ "$a" == --intruder ]] && intruder=1; done
command -v openssl > /dev/null || { echo "make-certs: needs openssl" >&2; exit 1; }
mkdir -p "$out"
cd "$out"
days=3650
subj="/C=XX/O=SRMT fleet"

# A CA: an EC P-256 key and a self-signed certificate.
make_ca() {
  local n=$1 cn=$2
  openssl ecparam -name prime256v1 -genkey -noout -out "$n-key.pem"
  openssl req -x509 -new -key "$n-key.pem" -sha256 -days "$days" -subj "$subj/CN=$cn" \
    -out "$n.pem"
}
# A participant's key and certificate, signed by CA `ca`.
make_cert() {
  local ca=$1 n=$2
  openssl ecparam -name prime256v1 -genkey -noout -out "$n-key.pem"
  openssl req -new -key "$n-key.pem" -subj "$subj/CN=$n" -out "$n.csr"
  openssl x509 -req -in "$n.csr" -CA "$ca.pem" -CAkey "$ca-key.pem" -CAcreateserial -sha256 \
    -days "$days" -out "$n.pem" 2> /dev/null
  rm -f "$n.csr"
}

make_ca ca "SRMT fleet CA"
for role in learner actor monitor; do make_cert ca "$role"; done

cat > governance.xml <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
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
XML

grant() {  # grant ROLE "PUBLISH TOPICS" "SUBSCRIBE TOPICS"
  local role=$1 pub=$2 sub=$3 t
  echo "    <grant name=\"${role}_grant\">"
  echo "      <subject_name>CN=$role, O=SRMT fleet, C=XX</subject_name>"
  echo "      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after></validity>"
  echo "      <allow_rule>"
  echo "        <domains><id_range><min>0</min><max>232</max></id_range></domains>"
  if [[ -n "$pub" ]]; then
    echo "        <publish><topics>"
    for t in $pub; do echo "          <topic>$t</topic>"; done
    echo "        </topics></publish>"
  fi
  if [[ -n "$sub" ]]; then
    echo "        <subscribe><topics>"
    for t in $sub; do echo "          <topic>$t</topic>"; done
    echo "        </topics></subscribe>"
  fi
  echo "      </allow_rule>"
  echo "      <default>DENY</default>"
  echo "    </grant>"
}
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
  echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
  echo '  <permissions>'
  grant learner "srmt/weights srmt/status srmt/status/learner srmt/metrics" "srmt/trajectories srmt/status srmt/metrics"
  grant actor "srmt/trajectories srmt/status srmt/metrics" "srmt/weights srmt/status/learner srmt/metrics"
  grant monitor "" "srmt/status srmt/metrics"
  echo '  </permissions>'
  echo '</dds>'
} > permissions.xml

for doc in governance permissions; do
  openssl smime -sign -in "$doc.xml" -text -out "$doc.smime" -signer ca.pem -inkey ca-key.pem
done

if [[ $intruder -eq 1 ]]; then
  # An outsider with a complete security setup of its own (intruder/: a CA nobody in the
  # fleet trusts, its certificate, governance and permissions granting it every topic), so
  # it can join the domain and try; the fleet must not authenticate it.
  mkdir -p intruder
  (
    cd intruder
    make_ca ca "Rogue CA"
    make_cert ca intruder
    cp ../governance.xml governance.xml
    sed -e 's|CN=learner, O=SRMT fleet|CN=intruder, O=SRMT fleet|' \
        -e 's|<topic>srmt/[a-z/]*</topic>|<topic>*</topic>|g' ../permissions.xml > permissions.xml
    for doc in governance permissions; do
      openssl smime -sign -in "$doc.xml" -text -out "$doc.smime" -signer ca.pem -inkey ca-key.pem
    done
    chmod 600 ./*-key.pem
  )
fi
chmod 600 ./*-key.pem
echo "make-certs: CA, learner/actor/monitor certificates and signed governance/permissions in $out"
