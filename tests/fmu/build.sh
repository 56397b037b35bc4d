#!/bin/sh
# build.sh OUT MKFMU BICYCLE_SO VENDOR_SO BICYCLE3_SO ONCE_SO CS_SO CS_NOSTATE_SO
#   CS_FIXED_SO CS_BAND_SO CS_CRASH_SO CS_HANG_SO CS3_SO VENDOR_CS_SO -- the test FMUs, good and bad,
# into the folder OUT (called by the Makefile).  Each bad one is broken in
# exactly one way; tests/test_fmu.c expects each reason.
set -eu
out=$1; mk=$2; bike=$3; vendor=$4; bike3=$5; once=$6
cs=$7; cs_nostate=$8; cs_fixed=$9; shift 9; cs_band=$1; cs_crash=$2; cs_hang=$3; cs3=$4; vendor_cs=$5
src=$(dirname "$0")
tmp=$out/xml
mkdir -p "$out" "$tmp"
B="binaries/linux64/bicycle.so=$bike"
md() { printf 'modelDescription.xml=%s' "$1"; }

# Good: mmd's names (FMI 2.0 and 3.0); a vendor's names with its mapping.
"$mk" "$out/bicycle.fmu" "$(md "$src/bicycle.xml")" "$B" resources/
"$mk" "$out/bicycle3.fmu" "$(md "$src/bicycle3.xml")" \
  "binaries/x86_64-linux/bicycle3.so=$bike3" resources/
"$mk" "$out/vendorcar.fmu" "$(md "$src/vendor.xml")" \
  "binaries/linux64/vendorcar.so=$vendor" resources/
cp "$src/vendor-map.ini" "$out/vendor-map.ini"

# Variants of bicycle.xml.
v() { sed "$2" "$src/bicycle.xml" >"$tmp/$1.xml"; }
v once 's/<ModelExchange modelIdentifier="bicycle"/& canBeInstantiatedOnlyOncePerProcess="true"/'
v events 's/numberOfEventIndicators="0"/numberOfEventIndicators="2"/'
v wrongver 's/fmiVersion="2.0"/fmiVersion="1.0"/'
v cosim 's/<ModelExchange /<CoSimulation /'
v dtd '1a <!DOCTYPE fmiModelDescription [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>'
v depvx 's/<Unknown index="11" dependencies="11"\/>/<Unknown index="11" dependencies="11 17"\/>/'
v depay 's/<Unknown index="21" dependencies="11 12 13 17"\/>/<Unknown index="21" dependencies="11 12 13 17 18"\/>/'
head -n 20 "$src/bicycle.xml" >"$tmp/badxml.xml"

# Co-Simulation: the bicycle stepping itself (bicycle_fmu.c -DCOSIM), as
# Co-Simulation only (with and without the FMU state, with a fixed step,
# with a Discard band), and with both interfaces.  The DefaultExperiment
# step is 1 ms, or 10 ms (cs10: the FMU's own step stays 1 ms).
ME='<ModelExchange modelIdentifier="bicycle"\/>'
CSA='modelIdentifier="bicyclecs" canHandleVariableCommunicationStepSize="true"'
DE1='<DefaultExperiment stepSize="0.001"\/>'
v cs "s/$ME/<CoSimulation $CSA canGetAndSetFMUstate=\"true\"\/>$DE1/"
v cs10 "s/$ME/<CoSimulation $CSA canGetAndSetFMUstate=\"true\"\/><DefaultExperiment stepSize=\"0.01\"\/>/"
# cskeep: vy has no start value, so a restart cannot set the whole state
# and the kept FMU state is what warm-starts a point.
sed -e "s/$ME/<CoSimulation $CSA canGetAndSetFMUstate=\"true\"\/>$DE1/" \
    -e 's/<Real start="0" unit="m\/s" nominal="1"\/>/<Real unit="m\/s" nominal="1"\/>/' \
    -e 's/name="vy" valueReference="11" causality="output" variability="continuous" initial="exact"/name="vy" valueReference="11" causality="output" variability="continuous"/' \
    "$src/bicycle.xml" >"$tmp/cskeep.xml"
v csnostate "s/$ME/<CoSimulation $CSA\/>$DE1/"
v csfixed "s/$ME/<CoSimulation modelIdentifier=\"bicyclecs\" canGetAndSetFMUstate=\"true\"\/>$DE1/"
v dual "s/$ME/<ModelExchange modelIdentifier=\"bicyclecs\"\/><CoSimulation $CSA canGetAndSetFMUstate=\"true\"\/>$DE1/"
C="binaries/linux64/bicyclecs.so"
"$mk" "$out/cs.fmu" "$(md "$tmp/cs.xml")" "$C=$cs"
"$mk" "$out/cs10.fmu" "$(md "$tmp/cs10.xml")" "$C=$cs"
"$mk" "$out/dual.fmu" "$(md "$tmp/dual.xml")" "$C=$cs"
"$mk" "$out/cskeep.fmu" "$(md "$tmp/cskeep.xml")" "$C=$cs"
"$mk" "$out/csnostate.fmu" "$(md "$tmp/csnostate.xml")" "$C=$cs_nostate"
"$mk" "$out/csfixed.fmu" "$(md "$tmp/csfixed.xml")" "$C=$cs_fixed"
"$mk" "$out/csband.fmu" "$(md "$tmp/cs.xml")" "$C=$cs_band"
"$mk" "$out/cscrash.fmu" "$(md "$tmp/cs.xml")" "$C=$cs_crash"
"$mk" "$out/cshang.fmu" "$(md "$tmp/cs.xml")" "$C=$cs_hang"
# The vendor's names as Co-Simulation (bicycle_fmu.c -DVENDOR -DCOSIM),
# through a mapping file that is vendor-map.ini but for its FMU.
sed "s/<ModelExchange modelIdentifier=\"vendorcar\"\/>/<CoSimulation modelIdentifier=\"vendorcarcs\" canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUstate=\"true\"\/>$DE1/" \
  "$src/vendor.xml" >"$tmp/vendorcs.xml"
"$mk" "$out/vendorcarcs.fmu" "$(md "$tmp/vendorcs.xml")" \
  "binaries/linux64/vendorcarcs.so=$vendor_cs"
sed -e 's/^file = vendorcar.fmu$/file = vendorcarcs.fmu/' -e 's/^name = vendorcar$/name = vendorcarcs/' \
  "$src/vendor-map.ini" >"$out/vendorcs-map.ini"
# FMI 3.0 Co-Simulation: bicycle_fmu3.c -DCOSIM, Co-Simulation only.
sed 's/<ModelExchange modelIdentifier="bicycle3"\/>/<CoSimulation modelIdentifier="bicycle3cs" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"\/><DefaultExperiment stepSize="0.001"\/>/' \
  "$src/bicycle3.xml" >"$tmp/cs3.xml"
"$mk" "$out/cs3.fmu" "$(md "$tmp/cs3.xml")" "binaries/x86_64-linux/bicycle3cs.so=$cs3"
# once.fmu: the flag, and a binary that keeps it (bicycle_fmu.c -DONCE).
"$mk" "$out/once.fmu" "$(md "$tmp/once.xml")" "binaries/linux64/bicycle.so=$once"
for n in events wrongver cosim dtd badxml depvx depay; do
  "$mk" "$out/$n.fmu" "$(md "$tmp/$n.xml")" "$B"
done
printf '[fmu]\nfile = events.fmu\nevents = ignore\n' >"$out/events-map.ini"

# Bad archives.
"$mk" "$out/nomd.fmu" "$B"
"$mk" "$out/nobinary.fmu" "$(md "$src/bicycle.xml")" "binaries/win64/bicycle.dll=$bike"
"$mk" "$out/nobinary3.fmu" "$(md "$src/bicycle3.xml")" "binaries/linux64/bicycle3.so=$bike3"
"$mk" "$out/dotdot.fmu" "$(md "$src/bicycle.xml")" "$B" "resources/../../escaped.txt=$src/bicycle.xml"
"$mk" "$out/absolute.fmu" "$(md "$src/bicycle.xml")" "$B" "/tmp/mmd-fmu-escaped.txt=$src/bicycle.xml"
"$mk" "$out/backslash.fmu" "$(md "$src/bicycle.xml")" "$B" "resources\\..\\escaped.txt=$src/bicycle.xml"
"$mk" "$out/drive.fmu" "$(md "$src/bicycle.xml")" "$B" "C:/escaped.txt=$src/bicycle.xml"
"$mk" "$out/symlink.fmu" "$(md "$src/bicycle.xml")" "$B" "resources@/etc"
# 300 MiB of zeros: above the 256 MiB limit, about 300 KB deflated.
"$mk" "$out/bomb.fmu" "$(md "$src/bicycle.xml")" "$B" "resources/zeros.bin%314572800"
cp "$src/bicycle.xml" "$out/notzip.fmu"

# Hostile modelDescription.xml (tests/test_hostile.c): a dependency list
# with '+' (once overran the list), references that are no integers or
# are shared, an attribute beyond the XML reader's limit.
v depplus 's/dependencies="11"/dependencies="11+11+11+11+11+11+11+11+11+11"/'
v vrshared 's/name="steer" valueReference="16"/name="steer" valueReference="10"/'
v vrzero 's/valueReference="[0-9]*"/valueReference="0"/'
sed 's/name="steer" valueReference="16"/name="steer" valueReference="1e300"/' \
  "$src/bicycle3.xml" >"$tmp/vr1e300.xml"
{ sed -n 1p "$src/bicycle.xml"
  printf '<fmiModelDescription fmiVersion="2.0" guid="x" description="'
  head -c 20971520 /dev/zero | tr '\0' x
  printf '"/>\n'; } >"$tmp/bigattr.xml"
for n in depplus vrshared vrzero bigattr; do
  "$mk" "$out/$n.fmu" "$(md "$tmp/$n.xml")" "$B"
done
"$mk" "$out/vr1e300.fmu" "$(md "$tmp/vr1e300.xml")" \
  "binaries/x86_64-linux/bicycle3.so=$bike3"
sed 's/^T_RR = 0.5 \* drive$/T_RR = 1e200 * 1e200 * drive/' \
  "$src/vendor-map.ini" >"$out/infcoef-map.ini"

# Hostile trees: a name of 40 components, one of 4,000 bytes given twice,
# and a folder bomb: 400 entries that imply 12,000 folders (the folders
# count against the 10,000 entries).
deep=$(printf 'a/%.0s' $(seq 40))
long=$(printf 'b%.0s' $(seq 4000))
"$mk" "$out/deep.fmu" "$(md "$src/bicycle.xml")" "$B" "resources/$deep"
"$mk" "$out/longname.fmu" "$(md "$src/bicycle.xml")" "$B" \
  "resources/$long=$src/bicycle.xml" "resources/$long=$src/bicycle.xml"
set -- "$(md "$src/bicycle.xml")" "$B"
chain=$(printf 'd/%.0s' $(seq 30))
for i in $(seq 400); do set -- "$@" "resources/$i/$chain"; done
"$mk" "$out/dirbomb.fmu" "$@"
