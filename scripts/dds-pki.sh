#!/bin/sh
# dds-pki.sh: a demo PKI for DDS Security (docs/security.md) made with openssl: one certificate
# authority (identity and permissions CA), a signed governance document (authenticated
# participants only, protected discovery and liveliness, encrypted topics, read and write
# access control) and, per participant, an identity, its key and signed permissions:
#   robot_N   may publish the Estimate and Sweep topics (both naming schemes, --ros2 included)
#             in partition robot_N only: arrest-replay --dds-security OUT/robot_N --robot-id N
#   ground    may subscribe to them in every robot_* partition and publish nothing:
#             arrest-listen --dds-security OUT/ground
#   decoy     (--decoy) a certificate of the same CA whose permissions cover only the topic
#             ArrestDecoy: a participant with the wrong permissions, for tests
#
# Usage: scripts/dds-pki.sh [--ca-name NAME] [--decoy] OUTDIR [ROBOT_ID...]
#   ROBOT_ID  robots to make identities for (default: 1)
#   --ca-name the CA's common name (default "arrest demo CA"); two runs into two OUTDIRs make
#             two unrelated CAs
# Each participant directory holds what --dds-security DIR reads: identity_ca.pem,
# permissions_ca.pem, identity.pem, identity_key.pem, governance.p7s, permissions.p7s.
#
# Demo keys only: unencrypted private keys, 10-year validity. Keys are never committed: OUTDIR
# may not be inside a git work tree unless git ignores it (build/ is ignored).
set -eu

ca_name="arrest demo CA"
decoy=0
while [ $# -gt 0 ]; do
    case $1 in
    --ca-name) ca_name=${2:?dds-pki.sh: --ca-name needs a name}; shift 2 ;;
    --decoy) decoy=1; shift ;;
    -h|--help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "dds-pki.sh: unknown option '$1'" >&2; exit 2 ;;
    *) break ;;
    esac
done
if [ $# -lt 1 ]; then
    echo "usage: dds-pki.sh [--ca-name NAME] [--decoy] OUTDIR [ROBOT_ID...]" >&2
    exit 2
fi
out=$1
shift
robots=${*:-1}
for id in $robots; do
    case $id in
    ''|*[!0-9]*) echo "dds-pki.sh: robot id '$id' is not a non-negative integer" >&2; exit 2 ;;
    esac
done
command -v openssl > /dev/null || { echo "dds-pki.sh: needs openssl" >&2; exit 1; }

mkdir -p "$out"
out=$(cd "$out" && pwd)
# never inside a repository unless ignored there (private keys must not be committed)
if top=$(git -C "$out" rev-parse --show-toplevel 2> /dev/null) &&
    ! git -C "$top" check-ignore -q "$out"; then
    echo "dds-pki.sh: $out is inside the git work tree $top and not ignored: refusing to" \
         "write private keys there (use a directory outside, or under build/)" >&2
    exit 1
fi

umask 077
ca="$out/ca"
mkdir -p "$ca"
org="libarrest-demo"
if [ ! -f "$ca/ca_key.pem" ]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$ca/ca_key.pem"
    openssl req -x509 -new -key "$ca/ca_key.pem" -sha256 -days 3650 -out "$ca/ca.pem" \
        -subj "/O=$org/CN=$ca_name" 2> /dev/null
fi

# (Cyclone reads domain ids 0..230 in these documents)
domains='<domains><id_range><min>0</min><max>230</max></id_range></domains>'
xsd="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca"
hdr_of() { # hdr_of governance|permissions: XML declaration and root element
    printf '%s\n%s\n%s\n' '<?xml version="1.0" encoding="UTF-8"?>' \
        '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"' \
        "     xsi:noNamespaceSchemaLocation=\"${xsd}_$1.xsd\">"
}

sign() { # sign XML P7S: S/MIME signature by the CA (what the access control plugin checks)
    openssl smime -sign -text -in "$1" -out "$2" -signer "$ca/ca.pem" -inkey "$ca/ca_key.pem"
}

cat > "$ca/governance.xml" <<EOF
$(hdr_of governance)
  <domain_access_rules>
    <domain_rule>
      $domains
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
sign "$ca/governance.xml" "$ca/governance.p7s"

topics="<topics>"
set -f # the topic patterns below are for DDS, not for the shell
for t in ArrestEstimate ArrestSweep rt/arrest/estimate rt/arrest/sweep rt/*/arrest/estimate \
    rt/*/arrest/sweep; do
    topics="$topics<topic>$t</topic>"
done
topics="$topics</topics>"
set +f
not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d '+3650 days' +%Y-%m-%dT%H:%M:%S)

# participant NAME RULES: identity signed by the CA, permissions with the given allow rules
participant() {
    d="$out/$1"
    mkdir -p "$d"
    openssl ecparam -name prime256v1 -genkey -noout -out "$d/identity_key.pem"
    openssl req -new -key "$d/identity_key.pem" -subj "/O=$org/CN=$1" -out "$d/identity.csr"
    openssl x509 -req -in "$d/identity.csr" -CA "$ca/ca.pem" -CAkey "$ca/ca_key.pem" \
        -CAcreateserial -sha256 -days 3650 -out "$d/identity.pem" 2> /dev/null
    rm -f "$d/identity.csr"
    cp "$ca/ca.pem" "$d/identity_ca.pem"
    cp "$ca/ca.pem" "$d/permissions_ca.pem"
    cp "$ca/governance.p7s" "$d/governance.p7s"
    cat > "$d/permissions.xml" <<EOF
$(hdr_of permissions)
  <permissions>
    <grant name="$1">
      <subject_name>O=$org,CN=$1</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        $domains
        $2
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
    sign "$d/permissions.xml" "$d/permissions.p7s"
}

part() { # part NAME: a partitions element
    printf '<partitions><partition>%s</partition></partitions>' "$1"
}
for id in $robots; do
    participant "robot_$id" "<publish>$topics$(part "robot_$id")</publish>"
done
participant ground "<subscribe>$topics$(part 'robot_*')</subscribe>"
names="robot_$(echo "$robots" | sed 's/ /, robot_/g'), ground"
if [ "$decoy" = 1 ]; then
    decoy_topics="<topics><topic>ArrestDecoy</topic></topics>"
    participant decoy "<publish>$decoy_topics</publish><subscribe>$decoy_topics</subscribe>"
    names="$names, decoy"
fi
echo "dds-pki.sh: CA '$ca_name' and participants $names in $out"
