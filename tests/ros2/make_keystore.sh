#!/usr/bin/env bash
# An SROS2 keystore made with openssl alone, in the layout `ros2 security create_keystore / create_enclave` writes:
#   make_keystore.sh DIR ENCLAVE...   (e.g. /artvs_servo_node /test_peer)
# One CA signs the identities and the documents (SROS2 uses one for both); the governance refuses unauthenticated
# participants and encrypts everything; the permissions let every enclave use every topic on every domain.
set -euo pipefail
dir=$1
shift
mkdir -p "$dir/public" "$dir/private" "$dir/enclaves"
cd "$dir"
q() { "$@" >/dev/null 2>&1; }
q openssl ecparam -name prime256v1 -genkey -noout -out private/ca.key.pem
q openssl req -x509 -new -key private/ca.key.pem -subj "/CN=artvs_test_ca" -days 3650 -sha256 -out public/ca.cert.pem
cat > governance.xml <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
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
q openssl smime -sign -in governance.xml -text -out governance.p7s -signer public/ca.cert.pem \
  -inkey private/ca.key.pem
for enclave in "$@"; do
  name=${enclave#/}
  e="enclaves/$name"
  mkdir -p "$e"
  q openssl ecparam -name prime256v1 -genkey -noout -out "$e/key.pem"
  q openssl req -new -key "$e/key.pem" -subj "/CN=$name" -out "$e/req.csr"
  q openssl x509 -req -in "$e/req.csr" -CA public/ca.cert.pem -CAkey private/ca.key.pem -CAcreateserial \
    -days 3650 -sha256 -out "$e/cert.pem"
  cat > "$e/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2035-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  q openssl smime -sign -in "$e/permissions.xml" -text -out "$e/permissions.p7s" -signer public/ca.cert.pem \
    -inkey private/ca.key.pem
  cp public/ca.cert.pem "$e/identity_ca.cert.pem"
  cp public/ca.cert.pem "$e/permissions_ca.cert.pem"
  cp governance.p7s "$e/governance.p7s"
done
