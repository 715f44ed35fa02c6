#!/usr/bin/env bash
# Makes the DDS Security material of a magtensor deployment (Fast DDS builtin PKI-DH,
# Access-Permissions, AES-GCM-GMAC) with openssl:
#   OUT/ca.pem, OUT/ca.key              CA of identities and of permissions (keep ca.key offline)
#   OUT/governance.xml, .p7s            domain rules: authenticated, encrypted, access-controlled
#   OUT/identities/<id>.pem, <id>.key   one certificate + private key per component
#   OUT/permissions/<id>.xml, .p7s      what each identity may publish (signed by the CA)
# Usage: make-security.sh OUT [identities-file | id:role ...]
#   default identities: identities.txt beside this script. Re-running adds/renews identities
#   with the same CA (an existing OUT/ca.key is reused). Private keys are mode 0600 and are
#   never committed: generate into a build or deployment directory.
# Options (environment): MAGTENSOR_SEC_DAYS (certificate/permission validity, default 365),
#   MAGTENSOR_SEC_DOMAINS ("min max", default "0 232").
set -euo pipefail
out=${1:?usage: make-security.sh OUT [identities-file | id:role ...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
days=${MAGTENSOR_SEC_DAYS:-365}
read -r dmin dmax <<<"${MAGTENSOR_SEC_DOMAINS:-0 232}"
umask 077
mkdir -p "$out/identities" "$out/permissions"
[ -L "$out" ] && { echo "make-security.sh: $out is a symlink; refusing" >&2; exit 2; }

entries=()
if [ $# -eq 0 ] || { [ $# -eq 1 ] && [ -f "$1" ]; }; then
  file=${1:-$here/identities.txt}
  while read -r id role _; do
    [ -z "${id:-}" ] || [ "${id:0:1}" = "#" ] && continue
    entries+=("$id:$role")
  done <"$file"
else
  entries=("$@")
fi

if [ ! -f "$out/ca.key" ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out "$out/ca.key" 2>/dev/null
  openssl req -new -x509 -sha256 -key "$out/ca.key" -out "$out/ca.pem" -days "$days" \
    -subj "/O=magtensor/CN=magtensor CA" 2>/dev/null
fi

not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

sign() {  # sign XML document $1 into $2 with the CA (S/MIME, as the builtin plugin reads it)
  openssl smime -sign -in "$1" -text -out "$2" -signer "$out/ca.pem" -inkey "$out/ca.key" 2>/dev/null
}

cat >"$out/governance.xml" <<GOV
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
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
GOV
sign "$out/governance.xml" "$out/governance.p7s"

topics_of() {  # topics a role may publish (besides its status)
  case "$1" in
    acquisition) echo "magtensor/raw_array_sample magtensor/navigation magtensor/truth" ;;
    compensation) echo "magtensor/tensor" ;;
    identifier) echo "magtensor/calibration" ;;
    localisation) echo "magtensor/target_estimate magtensor/target" ;;
    operator) echo "magtensor/calibration_request" ;;
    observer) echo "" ;;
    *) echo "make-security.sh: unknown role '$1'" >&2; return 1 ;;
  esac
}

for entry in "${entries[@]}"; do
  id=${entry%%:*}
  role=${entry#*:}
  [[ "$id" =~ ^[A-Za-z0-9._-]{1,63}$ ]] || { echo "make-security.sh: bad identity '$id'" >&2; exit 2; }
  publish=$(topics_of "$role")
  key="$out/identities/$id.key"
  openssl ecparam -name prime256v1 -genkey -noout -out "$key" 2>/dev/null
  openssl req -new -sha256 -key "$key" -subj "/O=magtensor/CN=$id" -out "$out/identities/$id.csr" 2>/dev/null
  openssl x509 -req -sha256 -in "$out/identities/$id.csr" -CA "$out/ca.pem" -CAkey "$out/ca.key" \
    -CAcreateserial -days "$days" -out "$out/identities/$id.pem" 2>/dev/null
  rm -f "$out/identities/$id.csr"
  {
    echo '<?xml version="1.0" encoding="utf-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"$id\">"
    echo "      <subject_name>CN=$id,O=magtensor</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    echo '      <allow_rule>'
    echo "        <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>"
    echo '        <publish><topics><topic>magtensor/status</topic>'
    for t in $publish; do echo "          <topic>$t</topic>"; done
    echo '        </topics></publish>'
    echo '        <subscribe><topics><topic>magtensor/*</topic></topics></subscribe>'
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } >"$out/permissions/$id.xml"
  sign "$out/permissions/$id.xml" "$out/permissions/$id.p7s"
done
chmod 0644 "$out/ca.pem" "$out/governance.xml" "$out/governance.p7s" "$out"/identities/*.pem "$out"/permissions/*
echo "make-security.sh: ${#entries[@]} identities in $out"
