#!/bin/sh
# test_cli.sh - end-to-end checks of the texgen command-line tool against hand-computed values.
#
# usage: test_cli.sh PATH/TO/texgen
# Every check runs; the script lists each failure and exits 1 if there was any, 0 otherwise.
set -eu

if [ "$#" -ne 1 ] || [ ! -x "$1" ]; then
    echo "usage: $0 PATH/TO/texgen" >&2
    exit 2
fi
T=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fails=0
checks=0
# The checks that the best ISA is in use assume no cap from the caller's environment.
TEXGEN_ISA_SET=0
[ -z "${TEXGEN_ISA+x}" ] || TEXGEN_ISA_SET=1

fail() {
    echo "FAIL: $*" >&2
    fails=$((fails + 1))
}

# same NAME WANT_FILE GOT_FILE: every line of WANT (blank-separated numbers) must match the same
# line of GOT field by field within 1e-6 relative; GOT may have more fields per line (compared
# only as far as WANT goes) but exactly as many lines, and every field must be a plain number
# or the stage separator "|", which must stand exactly where WANT has one.
same() {
    awk -v tol=1e-6 '
        function abs(x) { return x < 0 ? -x : x }
        FNR == NR { want[FNR] = $0; nw = FNR; next }
        {
            ng = FNR
            n = split(want[FNR], w, " ")
            if (NF < n) { bad = 1; next }
            for (i = 1; i <= NF; i++)
                if ($i != "|" && $i !~ /^-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/) bad = 1
            for (i = 1; i <= n; i++) {
                if (w[i] == "|" || $i == "|") { if (w[i] != $i) bad = 1; continue }
                if (abs($i - w[i]) > tol * (1 + abs(w[i]))) bad = 1
            }
        }
        END { exit (bad || ng != nw) ? 1 : 0 }' "$2" "$3"
}

# eval_is NAME 'EXPECTED LINES' 'INPUT LINES' EVAL-ARGS...
eval_is() {
    name=$1 want=$2 input=$3
    shift 3
    checks=$((checks + 1))
    printf '%s\n' "$want" >"$tmp/want"
    st=0
    printf '%s\n' "$input" | "$T" eval "$@" >"$tmp/got" 2>"$tmp/err" || st=$?
    if [ "$st" -ne 0 ]; then
        fail "$name: exit status $st: $(cat "$tmp/err")"
    elif ! same "$name" "$tmp/want" "$tmp/got"; then
        fail "$name: got '$(tr '\n' '|' <"$tmp/got")', want '$(printf '%s' "$want" | tr '\n' '|')'"
    fi
}

# eval_fails NAME 'INPUT' 'STDERR PATTERN' EVAL-ARGS...: exit status 2, nothing on stdout, and a
# message matching the pattern (grep -E) on stderr. INPUT is printf %b text (\n = newline).
eval_fails() {
    name=$1 input=$2 pattern=$3
    shift 3
    checks=$((checks + 1))
    st=0
    printf '%b' "$input" | "$T" eval "$@" >"$tmp/got" 2>"$tmp/err" || st=$?
    if [ "$st" -ne 2 ]; then
        fail "$name: exit status $st, want 2 ($(cat "$tmp/err"))"
    elif [ -s "$tmp/got" ]; then
        fail "$name: wrote to stdout despite the error: $(head -c 200 "$tmp/got")"
    elif ! grep -Eq -- "$pattern" "$tmp/err"; then
        fail "$name: stderr '$(cat "$tmp/err")' does not match '$pattern'"
    fi
}

# --------------------------------------------------------------------------------------------
# info

checks=$((checks + 1))
st=0
"$T" info >"$tmp/info" 2>"$tmp/err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "info: exit status $st: $(cat "$tmp/err")"
elif ! grep -Eq '^ISA in use: (scalar|sse2|avx2|avx512) ' "$tmp/info"; then
    fail "info: no 'ISA in use: <isa>' line"
else
    for want in 'CPU features' 'transform-normal' 'sdk-spheremap' \
        'GL_SPHERE_MAP' '--spheremap' '--projected-policy' 'Kernels'; do
        grep -q -- "$want" "$tmp/info" || fail "info: does not mention '$want'"
    done
fi

# The ISA section: best and cap lines, and one line per ISA saying whether this CPU supports it.
# isa_lines FILE: "ISA STATUS..." for the four per-ISA lines of an `info` output.
isa_lines() {
    awk '/^Per ISA/ { on = 1; next } on && /^$/ { exit } on { print }' "$1"
}
checks=$((checks + 1))
best=$(sed -n 's/^Best ISA: *\([a-z0-9]*\) .*/\1/p' "$tmp/info")
active=$(sed -n 's/^ISA in use: *\([a-z0-9]*\) .*/\1/p' "$tmp/info")
supported_isas=$(isa_lines "$tmp/info" | awk '$2 == "supported," { print $1 }' | tr '\n' ' ')
unsupported_isas=$(isa_lines "$tmp/info" | awk '$2 == "not" { print $1 }' | tr '\n' ' ')
case $best in
scalar | sse2 | avx2 | avx512) ;;
*) fail "info: no 'Best ISA: <isa>' line" ;;
esac
grep -Eq '^ISA cap: +(scalar|sse2|avx2|avx512) \(tg_isa_cap' "$tmp/info" ||
    fail "info: no 'ISA cap: <isa> (tg_isa_cap ...' line"
[ "$(isa_lines "$tmp/info" | wc -l)" -eq 4 ] || fail "info: want 4 per-ISA lines"
isa_lines "$tmp/info" | grep -q '^  scalar  supported' || fail "info: scalar is not listed as supported"
[ "$TEXGEN_ISA_SET" = 1 ] || isa_lines "$tmp/info" | grep -Eq "^  $best +supported, in use" ||
    fail "info: the best ISA ($best) is not listed as in use"
for i in $supported_isas; do
    # The best supported ISA is the last one listed as supported (they come in order).
    last_supported=$i
done
[ "${last_supported:-}" = "$best" ] || fail "info: best ISA $best, last supported ${last_supported:-none}"

# A cap below the best ISA: every supported ISA above it reads "above cap".
checks=$((checks + 1))
TEXGEN_ISA=scalar "$T" info >"$tmp/info.cap" 2>"$tmp/err" || fail "info with TEXGEN_ISA=scalar failed"
grep -Eq '^ISA in use: scalar ' "$tmp/info.cap" || fail "info: TEXGEN_ISA=scalar not in use"
grep -Eq '^ISA cap: +scalar ' "$tmp/info.cap" || fail "info: TEXGEN_ISA=scalar not shown as the cap"
grep -q '^  TEXGEN_ISA=scalar$' "$tmp/info.cap" || fail "info: TEXGEN_ISA=scalar not shown"
for i in $supported_isas; do
    [ "$i" = scalar ] && continue
    isa_lines "$tmp/info.cap" | grep -Eq "^  $i +supported, above cap" ||
        fail "info: with TEXGEN_ISA=scalar, $i is not 'supported, above cap'"
done

# --------------------------------------------------------------------------------------------
# eval: Direct3D, identity matrices unless given. Matrices are _11,_12,...,_44.

I16=1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1

# CAMERASPACENORMAL with identity World and View: N = n (not normalized by default); w = 0,
# as Windows writes it without a texture matrix (the 1 is only a texture matrix's input).
eval_is "d3d normal" "0.6 0.8 0 0
0 0 2 0" "0 0 0  0.6 0.8 0
1 2 3  0 0 2" --tci normal
# NORMALIZENORMALS: (0,0,2) -> (0,0,1).
eval_is "d3d normal normalized" "0 0 1 0" "1 2 3 0 0 2" --tci normal --normalizenormals 1

# World then View (WV = World * View): translate by (1,0,0), then scale by 2 -> P = (2,0,0);
# the other order would give (1,0,0).
eval_is "d3d world*view order" "2 0 0 0" "0 0 0 0 0 1" --tci position \
    --world 1,0,0,0,0,1,0,0,0,0,1,0,1,0,0,1 --view 2,0,0,0,0,2,0,0,0,0,2,0,0,0,0,1

# SDK mapping, identity WV: tu = 0.5(1 + nx) = 0.5, tv = 0.5(1 - ny) = 0.5 for n = (0,0,-1);
# n = (0.6,0.8,0): tu = 0.8, tv = 0.1.
eval_is "d3d sdk-spheremap" "0.5 0.5
0.8 0.1" "0 0 0 0 0 -1
0 0 0 0.6 0.8 0" --tci sdk-spheremap

# The legacy SDK loop skips nz' > 0 (here nz' = nz): that vertex keeps its input texcoords.
eval_is "d3d legacy loop keeps stale texcoords" "0.125 0.75
0.5 0.5" "0 0 0 0 0 1 0.125 0.75
0 0 0 0 0 -1 0.125 0.75" --tex-count 2 --legacy-sdk-loop
# ... and with no input texcoords the skipped vertex prints zeros.
eval_is "d3d legacy loop without texcoords" "0 0" "0 0 0 0 0 1" --legacy-sdk-loop

# Reflection, non-local viewer, N = (0,0,-1) facing the camera:
#   minus-z (default): R = (-2NzNx, -2NzNy, 1 - 2Nz^2) = (0,0,-1); doc: R = 2NzN - I = (0,0,1)
#   (x, y are 2*(-1)*0 = -0, printed as such).
eval_is "d3d reflection non-local minus-z" "0 0 -1 0" "0 0 5 0 0 -1" --tci reflection \
    --localviewer 0
eval_is "d3d reflection non-local doc" "-0 -0 1 0" "0 0 5 0 0 -1" --tci reflection \
    --localviewer 0 --nonlocal doc
# Local viewer: vertex (3,0,4), I = (0.6,0,0.8), N = (0,0,-1): N.I = -0.8,
# R = I - 2(N.I)N = (0.6, 0, 0.8 - 1.6) = (0.6, 0, -0.8).
eval_is "d3d reflection local" "0.6 0 -0.8 0" "3 0 4 0 0 -1" --tci reflection

# SPHEREMAP, vertex (0,0,5) so I = (0,0,1), N = (0.6,0,-0.8): N.I = -0.8,
#   R = I - 2(N.I)N = (0,0,1) + 1.6 N = (0.96, 0, -0.28).
#   lh-mirror: R' = normalize(Rx, Ry, Rz - 1) = (0.96, 0, -1.28)/1.6 = (0.6, 0, -0.8),
#     u = 0.5 R'x + 0.5 = 0.8, v = 0.5, the vector (u, v, 1, 0).
#   gl-verbatim: m = 2|R + (0,0,1)| = 2|(0.96, 0, 0.72)| = 2.4, u = 0.96/2.4 + 0.5 = 0.9,
#     v = 0.5, the vector (u, v, 0, 1).
#   Without a texture matrix components 2 and 3 are 0 (Windows); the policy's padding is what
#   a matrix would read.
#   N = (0,0,-1) gives R = (0,0,-1): fine for lh-mirror (centre, 0.5 0.5) and gl-verbatim's
#   singular point (m = 0), which texgen defines as (0.5, 0.5).
eval_is "d3d spheremap lh-mirror" "0.8 0.5 0 0
0.5 0.5 0 0" "0 0 5 0.6 0 -0.8
0 0 5 0 0 -1" --tci spheremap
eval_is "d3d spheremap gl-verbatim" "0.9 0.5 0 0
0.5 0.5 0 0" "0 0 5 0.6 0 -0.8
0 0 5 0 0 -1" --tci spheremap --spheremap gl-verbatim

# COUNT2 translation. A 2D passthrough texcoord is padded (s,t,1,0), so the translation is
# _31/_32: (0.25,0.5) + (0.1,0.2) = (0.35,0.7); components 2,3 are set to 0.
eval_is "d3d count2 passthru 2D translation" "0.35 0.7 0 0" "0 0 0 0 0 1 0.25 0.5" \
    --tex-count 2 --ttff count2 --texture-matrix 1,0,0,0,0,1,0,0,0.1,0.2,1,0,0,0,0,1
# A generated vector (N,1) takes its translation from _41/_42: (0,0,1,1) -> (0.5,0.25).
eval_is "d3d count2 normal translation" "0.5 0.25 0 0" "0 0 0 0 0 1" --tci normal \
    --ttff count2 --texture-matrix 1,0,0,0,0,1,0,0,0,0,1,0,0.5,0.25,0,1
# The article's S3 constant matrix on CAMERASPACENORMAL: u = 0.5 nx + 0.5, v = -0.5 ny + 0.5;
# n = (0.6,0.8,0) -> (0.8, 0.1), as the SDK mapping.
eval_is "d3d count2 S3 matrix" "0.8 0.1 0 0" "0 0 0 0.6 0.8 0" --tci normal --ttff count2 \
    --texture-matrix 0.5,0,0,0,0,-0.5,0,0,0,0,0,0,0.5,0.5,0,1
# COUNT3|PROJECTED divides by the third component: (2,4,2) -> (1,2,1), component 3 = 1 (the
# divisor, which Windows writes into w, divided by itself).
eval_is "d3d count3 projected" "1 2 1 1" "2 4 2 0 0 1" --tci position --ttff count3 --projected

# Every TEXTURETRANSFORMFLAGS value is accepted, as Windows accepts it: COUNT1|PROJECTED applies
# no matrix (COUNT1 as DISABLE) and divides by the last component the mode supplies, z = 8:
# (2,4,8) -> (0.25, 0.5, 1), w = 1.
eval_is "d3d count1 projected (Windows)" "0.25 0.5 1 1" "2 4 8 0 0 1" --tci position \
    --ttff count1 --projected

# Vertex blending, 1 weight: P = w0 (p World0) + (1 - w0)(p World1); World1 translates by
# (4,0,0); w0 = 0.25 -> P = (0.75*4, 0, 0) + p = (4,1,0).
eval_is "d3d vertex blend 1 weight" "4 1 0 0" "1 1 0 0 0 1 0.25" --tci position \
    --vertex-blend 1 --world1 1,0,0,0,0,1,0,0,0,0,1,0,4,0,0,1

# --------------------------------------------------------------------------------------------
# eval: OpenGL (glLoadMatrixf order).

# GL_SPHERE_MAP, modelview identity, vertex (0,0,-1), normal (0,0,1):
#   u = normalize(P) = (0,0,-1); n.u = -1; r = u - 2(n.u)n = (0,0,-1) + (0,0,2) = (0,0,1);
#   m = 2 sqrt(rx^2 + ry^2 + (rz+1)^2) = 2*2 = 4; s = rx/m + 0.5 = 0.5, t = ry/m + 0.5 = 0.5.
#   R and Q are not generated: the missing texcoord reads (0,0,0,1) -> r = 0, q = 1.
eval_is "gl sphere centre" "0.5 0.5 0 1" "0 0 -1 0 0 1" --api gl --texgen sphere
# Same vertex, n = (1,0,1)/sqrt(2): n.u = -1/sqrt(2), r = u + sqrt(2) n = (1,0,0);
#   m = 2 sqrt(1 + 0 + 1) = 2 sqrt(2); s = 1/(2 sqrt 2) + 0.5 = 0.8535533906, t = 0.5.
eval_is "gl sphere off-centre" "0.8535533906 0.5 0 1" "0 0 -1 0.7071067812 0 0.7071067812" \
    --api gl --texgen sphere
# GL_NORMAL_MAP on S,T,R; Q from the texcoord (q = 1 when none given).
eval_is "gl normal map" "0.6 0.8 0 1" "0 0 0 0.6 0.8 0" --api gl --texgen normal
# GL_EYE_LINEAR with the default planes S = (1,0,0,0), T = (0,1,0,0), R = Q = 0 and a
# modelview translating by (1,2,3) (m[12..14]): P = (2,3,4,1) for p = (1,1,1) -> (2,3,0,0);
# with --eye-plane-q 0,0,0,1 q = P.w = 1.
eval_is "gl eye-linear" "2 3 0 1" "1 1 1 0 0 1" --api gl --texgen eye-linear \
    --modelview 1,0,0,0,0,1,0,0,0,0,1,0,1,2,3,1 --eye-plane-q 0,0,0,1
# GL_OBJECT_LINEAR ignores the modelview: S plane (1,2,0,0.5) . (1,1,1,1) = 3.5.
eval_is "gl object-linear" "3.5 1 0 0" "1 1 1 0 0 1" --api gl --texgen object-linear \
    --object-plane-s 1,2,0,0.5 --modelview 2,0,0,0,0,2,0,0,0,0,2,0,0,0,0,1

# --------------------------------------------------------------------------------------------
# eval: several texture stages (--stage N; --tex-sets; one line per vertex, the stages' 4
# components separated by " | ").

# The issue's example: stage 0 PASSTHRU of set 0, stage 1 reflection through a COUNT3 matrix.
#   stage 0: set 0 = (0.25, 0.5), no texture matrix: (0.25, 0.5, 0, 0).
#   stage 1: vertex (3,0,4), N = (0,0,-1), local viewer: I = (0.6,0,0.8), N.I = -0.8,
#     R = I - 2(N.I)N = (0.6, 0, -0.8); (R, 1) * M with M = diag(2,1,1,1) and _43 = 0.5:
#     (0.6*2, 0, -0.8 + 0.5) = (1.2, 0, -0.3), component 3 set to 0 by COUNT3.
eval_is "stages: passthru + reflection count3" "0.25 0.5 0 0 | 1.2 0 -0.3 0" \
    "3 0 4 0 0 -1 0.25 0.5" --tex-count 2 --tci passthru \
    --stage 1 --tci reflection --ttff count3 --texture-matrix 2,0,0,0,0,1,0,0,0,0,1,0,0,0,0.5,1
# Two input sets (--tex-sets 2:3: set 0 two numbers, set 1 three, in that order after the
# normal), and options before any --stage are stage 0's: stage 0 reads set 1 (--tex-set 1),
# (1,2,3) padded (1,2,3,1), COUNT3 with the translation _41,_42 = (0.5, 0.25): (1.5, 2.25, 3),
# component 3 = 0; stage 1 CAMERASPACENORMAL with identity matrices: (0.6, 0.8, 0, 0).
eval_is "stages: tex-sets 2:3, tex-set 1" "1.5 2.25 3 0 | 0.6 0.8 0 0" \
    "0 0 0 0.6 0.8 0 0.25 0.5 1 2 3" --tex-sets 2:3 --tex-set 1 --ttff count3 \
    --texture-matrix 1,0,0,0,0,1,0,0,0,0,1,0,0.5,0.25,0,1 --stage 1 --tci normal
# A stage named but given no option keeps the defaults: stage 1 PASSTHRU of its own set 1,
# which the vertex does not have (zeros); stage 0's --tci came before any --stage.
eval_is "stages: stage 1 defaults" "0.6 0.8 0 0 | 0 0 0 0" "0 0 0 0.6 0.8 0" --tci normal \
    --stage 1
# --stage may go back: stage 1 is set first, then stage 0; stage_count is 1 + the highest.
#   stage 0 CAMERASPACEPOSITION (identity WV): P = (2,4,8), w = 0 without a matrix.
eval_is "stages: back to stage 0" "2 4 8 0 | 0.6 0.8 0 0" "2 4 8 0.6 0.8 0" --stage 1 \
    --tci normal --stage 0 --tci position
# GL units: unit 0 sphere map at the centre (0.5, 0.5; r, q from set 0, absent: 0, 1); unit 1
# GL_NORMAL_MAP on S,T,R: N = (0,0,1), q from set 1, absent: 1.
eval_is "stages: gl sphere + normal map" "0.5 0.5 0 1 | 0 0 1 1" "0 0 -1 0 0 1" --api gl \
    --texgen sphere --stage 1 --texgen normal
# GL unit i reads set i: set 0 has no numbers (0,0,0,1), set 1 (0.25, 0.75) padded GL's way.
eval_is "stages: gl unit 1 reads set 1" "0 0 0 1 | 0.25 0.75 0 1" "0 0 0 0 0 1 0.25 0.75" \
    --api gl --tex-sets 0:2 --stage 1
# Each stage's output is prefilled with the set it reads: the legacy SDK loop in stage 1 skips
# the vertex with nz' = nz = 1 > 0 and leaves set 1's (0.3, 0.4) there (0 in components 2, 3);
# the vertex with nz = -1 gets tu = 0.5(1 + nx) = 0.5, tv = 0.5(1 - ny) = 0.5, (tu, tv, 0, 1).
# Stage 0 is PASSTHRU of set 0 either way.
eval_is "stages: legacy loop keeps its own set" "0.1 0.2 0 0 | 0.3 0.4 0 0
0.1 0.2 0 0 | 0.5 0.5 0 1" "0 0 0 0 0 1 0.1 0.2 0.3 0.4
0 0 0 0 0 -1 0.1 0.2 0.3 0.4" --tex-sets 2:2 --stage 1 --legacy-sdk-loop
# One stage prints exactly as before: --stage 0 named changes no byte.
checks=$((checks + 1))
a=$(printf '0 0 0 0.6 0.8 0\n' | "$T" eval --tci normal)
b=$(printf '0 0 0 0.6 0.8 0\n' | "$T" eval --stage 0 --tci normal)
[ "$a" = "0.600000024 0.800000012 0 0" ] && [ "$a" = "$b" ] ||
    fail "one stage: '$a' / with --stage 0 '$b', want '0.600000024 0.800000012 0 0' twice"
# The separator is " | " exactly (and nothing after the last stage).
checks=$((checks + 1))
got=$(printf '2 4 8 0.6 0.8 0\n' | "$T" eval --tci position --stage 1 --tci normal)
[ "$got" = "2 4 8 0 | 0.600000024 0.800000012 0 0" ] ||
    fail "stages: line '$got', want '2 4 8 0 | 0.600000024 0.800000012 0 0'"

# --------------------------------------------------------------------------------------------
# eval: input format and chunking.

# Comments, blank lines, CRLF, hex floats, explicit --input.
printf '# header\n\n   # indented comment\n0 0 0 0x1.8p-1 0.8 0\r\n' >"$tmp/in.txt"
eval_is "comments, CRLF, hex" "0.75 0.8 0 0" "" --tci normal --input "$tmp/in.txt"

# More vertices than one chunk (4096): every line must equal the single-vertex answer.
checks=$((checks + 1))
awk 'BEGIN { for (i = 0; i < 9000; i++) { a = i * 0.0007
    printf "%.6f %.6f %.6f %.6f %.6f %.6f\n", sin(a), cos(a), 2 + a, 0.6 * cos(a), 0.6 * sin(a), -0.8 } }' \
    >"$tmp/many.txt"
"$T" eval --tci reflection --input "$tmp/many.txt" >"$tmp/many.out"
for n in 1 4096 4097 8193 9000; do
    sed -n "${n}p" "$tmp/many.txt" | "$T" eval --tci reflection >"$tmp/one.out"
    sed -n "${n}p" "$tmp/many.out" >"$tmp/many.line"
    cmp -s "$tmp/one.out" "$tmp/many.line" || fail "chunking: line $n differs from its single-vertex result"
done
[ "$(wc -l <"$tmp/many.out")" -eq 9000 ] || fail "chunking: $(wc -l <"$tmp/many.out") lines, want 9000"
# ... and with two stages (one plan, out[] of two sets per chunk).
checks=$((checks + 1))
"$T" eval --tci reflection --stage 1 --tci normal --input "$tmp/many.txt" >"$tmp/many2.out"
for n in 1 4097 9000; do
    sed -n "${n}p" "$tmp/many.txt" | "$T" eval --tci reflection --stage 1 --tci normal >"$tmp/one.out"
    sed -n "${n}p" "$tmp/many2.out" >"$tmp/many.line"
    cmp -s "$tmp/one.out" "$tmp/many.line" ||
        fail "chunking, two stages: line $n differs from its single-vertex result"
done
[ "$(wc -l <"$tmp/many2.out")" -eq 9000 ] || fail "chunking, two stages: want 9000 lines"

# The exact tier is bit-identical on every ISA: the output under TEXGEN_ISA=scalar (the
# library's ISA cap) must equal the native one byte for byte.
V=0.8,0.1,-0.3,0,0.2,0.9,0.4,0,0.3,-0.5,0.85,0,0.5,-1,3,1
for args in "--tci reflection --view $V" "--tci spheremap --view $V" \
    "--tci normal --normalizenormals 1 --ttff count3 --projected --view $V" \
    "--api gl --texgen sphere --modelview $V"; do
    checks=$((checks + 1))
    # shellcheck disable=SC2086 # $args is a list of options
    "$T" eval $args --input "$tmp/many.txt" >"$tmp/native.out"
    # shellcheck disable=SC2086
    TEXGEN_ISA=scalar "$T" eval $args --input "$tmp/many.txt" >"$tmp/scalar.out"
    cmp -s "$tmp/native.out" "$tmp/scalar.out" ||
        fail "exact tier: native ISA and TEXGEN_ISA=scalar differ for: ${args%% --*}"
    # --isa scalar always works and, in the exact tier, prints the native bytes; so does every
    # other ISA this CPU supports, forced with --isa.
    for i in scalar $supported_isas; do
        checks=$((checks + 1))
        st=0
        # shellcheck disable=SC2086
        "$T" eval $args --isa "$i" --input "$tmp/many.txt" >"$tmp/isa.out" 2>"$tmp/err" || st=$?
        if [ "$st" -ne 0 ]; then
            fail "--isa $i: exit status $st: $(cat "$tmp/err")"
        elif ! cmp -s "$tmp/native.out" "$tmp/isa.out"; then
            fail "exact tier: native ISA and --isa $i differ for: ${args%% --*}"
        fi
    done
done

# The precise tier: the same bytes on every ISA too, and values a float evaluation misses.
for args in "--tci reflection --view $V" "--tci spheremap --normalizenormals 1 --view $V" \
    "--api gl --texgen sphere --modelview $V"; do
    # shellcheck disable=SC2086
    "$T" eval $args --tier precise --isa scalar --input "$tmp/many.txt" >"$tmp/precise.scalar"
    for i in $supported_isas; do
        checks=$((checks + 1))
        # shellcheck disable=SC2086
        "$T" eval $args --tier precise --isa "$i" --input "$tmp/many.txt" >"$tmp/precise.isa" 2>&1
        cmp -s "$tmp/precise.scalar" "$tmp/precise.isa" ||
            fail "precise tier: --isa scalar and --isa $i differ for: ${args%% --*}"
    done
done
# A mixed-scale reflection (issue 12's): R.x = -2 (N.I) N.x with I = P/|P|, P = (1e-21, 0, 1e16)
# and N = (1e20, 0, 0) as floats is -1999.99996218... (worked out in 60 digits); the float
# nearest is -2000 (the neighbour -1999.99988 is 8.4e-5 away). The precise tier rounds once and
# prints -2000; the exact tier's float steps land on -1999.99988 (printed to 9 digits, so the
# check is on the text).
checks=$((checks + 1))
got=$(printf '1e-21 0 1e16 1e20 0 0\n' | "$T" eval --tci reflection --tier precise 2>&1)
[ "$got" = "-2000 0 1 0" ] || fail "precise: mixed-scale reflection gave '$got', want '-2000 0 1 0'"

# --isa on this CPU: an ISA it lacks is refused with status 1 before any input is read (here: an
# input file that does not exist, and no output file is created).
for i in $unsupported_isas; do
    checks=$((checks + 1))
    st=0
    "$T" eval --isa "$i" --input "$tmp/none" --output "$tmp/refused.out" >"$tmp/got" 2>"$tmp/err" ||
        st=$?
    if [ "$st" -ne 1 ]; then
        fail "--isa $i (unsupported here): exit status $st, want 1 ($(cat "$tmp/err"))"
    elif [ "$(cat "$tmp/err")" != "texgen: --isa $i: this CPU does not support $i (best: $best)" ]; then
        fail "--isa $i (unsupported here): stderr '$(cat "$tmp/err")'"
    elif [ -s "$tmp/got" ] || [ -e "$tmp/refused.out" ]; then
        fail "--isa $i (unsupported here): wrote output"
    fi
done

# --------------------------------------------------------------------------------------------
# eval: errors (exit 2, message, nothing written).

eval_fails "malformed line" '0 0 0 0 0 1\n# c\n0 0 x 0 0 1\n' '^texgen: <stdin>:3: ' --tci normal
eval_fails "too few numbers" '0 0 0 0 0\n' '<stdin>:1: .*expected 6 numbers' --tci normal
eval_fails "too many numbers" '0 0 0 0 0 1 1\n' '<stdin>:1: .*got 7' --tci normal
eval_fails "missing texcoords" '0 0 0 0 0 1 0.5\n' '<stdin>:1: .*expected 8' --tex-count 2
eval_fails "trailing garbage" '0 0 0 0 0 1x\n' '<stdin>:1: ' --tci normal
eval_fails "non-finite input" '0 0 0 0 0 inf\n' '<stdin>:1: .*not finite' --tci normal
eval_fails "out of float range" '0 0 0 0 0 1e39\n' '<stdin>:1: .*range' --tci normal
eval_fails "error after a full chunk" "$(cat "$tmp/many.txt")
1 2 3
" "<stdin>:9001: " --tci reflection
eval_fails "bad matrix (15 numbers)" '' 'world.*16.*15' \
    --world 1,0,0,0,0,1,0,0,0,0,1,0,0,0,0
eval_fails "bad matrix (junk)" '' 'texture-matrix' --texture-matrix 1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1q
eval_fails "non-finite matrix" '' 'view' --view nan,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1
eval_fails "bad plane (3 numbers)" '' 'eye-plane-s' --api gl --eye-plane-s 1,0,0
eval_fails "unknown option" '' 'unknown option' --no-such-option
eval_fails "missing option value" '' 'needs a value' --tci
eval_fails "bad enum value" '' 'tci' --tci sideways
eval_fails "option of the other API" '' 'OpenGL' --texgen sphere
eval_fails "tex-count out of range" '' 'tex-count' --tex-count 5
# Texture stages and input sets.
eval_fails "stage 8" '0 0 0 0 0 1\n' "^texgen eval: --stage: '8' is outside 0\\.\\.7" --stage 8
eval_fails "stage not a number" '' "^texgen eval: --stage: 'one' is not a whole number" --stage one
eval_fails "tex-sets 5" '0 0 0 0 0 1\n' "^texgen eval: --tex-sets: set 0: '5' is outside 0\\.\\.4" \
    --tex-sets 5
eval_fails "tex-sets 2:5" '' "^texgen eval: --tex-sets: set 1: '5' is outside 0\\.\\.4" --tex-sets 2:5
eval_fails "tex-sets trailing colon" '' "^texgen eval: --tex-sets: '2:' is not a list of set sizes" \
    --tex-sets 2:
eval_fails "tex-sets leading colon" '' "--tex-sets: ':3' is not a list of set sizes" --tex-sets :3
eval_fails "tex-sets empty" '' "--tex-sets: '' is not a list of set sizes" --tex-sets=
eval_fails "tex-sets commas" '' "--tex-sets: set 0: '2,3' is not a whole number" --tex-sets 2,3
eval_fails "tex-sets nine sets" '' "--tex-sets: '1:1:1:1:1:1:1:1:1' gives more than 8 sets" \
    --tex-sets 1:1:1:1:1:1:1:1:1
eval_fails "tex-set 8" '' "^texgen eval: --tex-set: '8' is outside 0\\.\\.7" --tex-set 8
eval_fails "tex-set is Direct3D's" '' "--tex-set is a Direct3D option" --api gl --tex-set 1
# the line's count follows the sets: 6 + 2 + 3 = 11 numbers
eval_fails "tex-sets: too few numbers" '0 0 0 0 0 1 0.5 0.5\n' \
    '<stdin>:1: expected 11 numbers \(x y z nx ny nz, texcoord sets 2:3\), got 8' --tex-sets 2:3
# per-stage checks name the stage: the legacy loop's conflict, a state the library rejects
eval_fails "stage 1 legacy conflict" '' "stage 1: --legacy-sdk-loop conflicts with --tci normal" \
    --stage 1 --legacy-sdk-loop --tci normal
eval_fails "stage 1 invalid state" '0 0 0 0 0 1\n' "invalid state: stage\\[1\\]\\.ttff" \
    --stage 1 --tci sdk-spheremap --ttff count2
# a stage option before any --stage is stage 0's: here its error is stage 0's, not stage 1's
eval_fails "option before --stage is stage 0's" '0 0 0 0 0 1\n' "invalid state: stage\\[0\\]\\.ttff" \
    --tci sdk-spheremap --ttff count2 --stage 1 --tci normal
eval_fails "missing input file" '' "$tmp/none" --input "$tmp/none"
eval_fails "unknown ISA" '0 0 0 0 0 1\n' "^texgen eval: --isa: unknown ISA 'avx3' \\(expected scalar\\|sse2\\|avx2\\|avx512\\)" \
    --isa avx3
eval_fails "empty ISA" '0 0 0 0 0 1\n' 'unknown ISA' --isa=
eval_fails "ISA name is case-sensitive" '0 0 0 0 0 1\n' 'unknown ISA' --isa SSE2
eval_fails "--isa without a value" '' 'needs a value' --isa
checks=$((checks + 1))
st=0
"$T" demo --isa neon >"$tmp/got" 2>"$tmp/err" || st=$?
if [ "$st" -ne 2 ] || [ -s "$tmp/got" ] || ! grep -q 'unknown ISA' "$tmp/err"; then
    fail "demo --isa neon: exit status $st, want 2 and a message ($(cat "$tmp/err"))"
fi

checks=$((checks + 1))
st=0
"$T" no-such-command >/dev/null 2>&1 || st=$?
[ "$st" -eq 2 ] || fail "unknown command: exit status $st, want 2"

# --help documents the line format and the options scripts use.
checks=$((checks + 1))
"$T" eval --help >"$tmp/help"
for want in 'x y z nx ny nz' '--tex-count' '--vertex-blend' '--legacy-sdk-loop' '--ttff' \
    '--projected-policy' '--eye-plane-s' '--object-plane-q' '--texgen' \
    '--isa scalar|sse2|avx2|avx512' '--stage N' '--tex-sets K0:K1' '--tex-set S' \
    '"s0 t0 r0 q0 | s1 t1 r1 q1"'; do
    grep -q -- "$want" "$tmp/help" || fail "eval --help does not mention '$want'"
done
checks=$((checks + 1))
"$T" demo --help >"$tmp/help"
grep -q -- '--isa' "$tmp/help" || fail "demo --help does not mention '--isa'"

# --------------------------------------------------------------------------------------------
# demo

checks=$((checks + 1))
st=0
"$T" demo --reps 3 >"$tmp/demo" 2>"$tmp/err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "demo: exit status $st: $(cat "$tmp/err") $(tail -5 "$tmp/demo")"
else
    for want in 'd3d legacy sdk loop' 'd3d spheremap lh-mirror' 'd3d spheremap gl-verbatim' \
        'd3d position count3|proj' 'd3d blend2 reflection' 'gl sphere' 'gl object-linear' \
        'front w/ stale'; do
        grep -qF -- "$want" "$tmp/demo" || fail "demo: summary lacks '$want'"
    done
    # Mode rows: NAME... VERTICES NS/VERTEX SMIN SMAX TMIN TMAX NONFINITE STAGES... (names have
    # no all-digit word, so the first one is the vertex count). Every mode must run, be timed
    # and give finite outputs. Camera rows: NAME (elev E) SKIPPED NZ>0 FRONT FRONT-STALE (P%):
    # the loop skips some vertices, exactly those Listing 1's test selects, and some
    # front-facing triangle has a stale vertex (the article's artifact; true of the default
    # 64x32 torus from every camera, not of every coarse mesh).
    awk '/^mode +vertices / { table = 1; next }
        table && /^$/ { table = 0 }
        table && ($1 == "d3d" || $1 == "gl") {
            rows++
            v = 0
            for (i = 2; i <= NF; i++) if ($i ~ /^[0-9]+$/) { v = i; break }
            if (!v || $(v + 1) !~ /^[0-9]+[.][0-9]+$/ || $(v + 6) != "0") {
                bad = 1; print "bad mode row: " $0 > "/dev/stderr"
            }
        }
        /^(edge-on|low|high|top-down|below) / {
            cams++
            if ($4 + 0 <= 0 || $4 != $5 || $6 + 0 <= 0 || $7 + 0 <= 0) {
                bad = 1; print "bad camera row: " $0 > "/dev/stderr"
            }
        }
        END { exit (bad || rows != 19 || cams != 5) }' "$tmp/demo" ||
        fail "demo: summary incomplete or inconsistent"
    grep -Eq '^tier in use: exact ' "$tmp/demo" || fail "demo: no 'tier in use: exact' line"
    grep -Eq "^ISA in use: ${active:-?} " "$tmp/demo" || fail "demo: no 'ISA in use: $active' line"
    # The per-ISA table: a header naming the four ISAs, then one row per mode with a number for
    # each ISA info calls supported ("skipped" for the others) and a speedup vs scalar beside
    # every SIMD number; then one quick-speed-check line per mode (informational: not judged).
    awk -v sup=" $supported_isas " '
        /^mode +scalar +sse2 +avx2 +avx512$/ { table = 1; next }
        table && /^$/ { table = 0 }
        table && ($1 == "d3d" || $1 == "gl") {
            rows++
            # The last four cells, taken from the right: "N.NNN (N.Nx)" or "skipped".
            line = $0
            for (c = 4; c >= 1; c--) {
                if (match(line, / +[0-9]+[.][0-9]+ [(][0-9]+[.][0-9]x[)]$/) ||
                    match(line, / +[0-9]+[.][0-9]+$/) || match(line, / +skipped$/)) {
                    cell[c] = substr(line, RSTART); sub(/^ +/, "", cell[c])
                    line = substr(line, 1, RSTART - 1)
                } else { cell[c] = "?" }
            }
            split("scalar sse2 avx2 avx512", isa, " ")
            for (c = 1; c <= 4; c++) {
                want_run = index(sup, " " isa[c] " ") > 0 || isa[c] == "scalar"
                if (want_run && (cell[c] !~ /^[0-9]/ || (c > 1 && cell[c] !~ /x[)]$/)) ||
                    !want_run && cell[c] != "skipped") {
                    bad = 1; print "bad per-ISA row (" isa[c] ": " cell[c] "): " $0 > "/dev/stderr"
                }
            }
        }
        /^Quick speed check/ { quick = 1; next }
        quick && /^  (d3d|gl) / { qrows++ }
        quick && /comparisons faster$/ { summary = 1 }
        END { exit (bad || rows != 19 || (sup != " " && (qrows != 19 || !summary))) }' "$tmp/demo" ||
        fail "demo: per-ISA table or quick speed check incomplete"
fi

# demo --isa scalar: every plan on scalar, and the per-ISA table has the scalar column only.
checks=$((checks + 1))
st=0
"$T" demo --isa scalar --reps 1 --segments 16,8 >"$tmp/demo" 2>"$tmp/err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "demo --isa scalar: exit status $st: $(cat "$tmp/err")"
elif ! grep -Eq '^ISA in use: scalar \(forced by --isa' "$tmp/demo"; then
    fail "demo --isa scalar: no 'ISA in use: scalar (forced by --isa' line"
elif ! grep -q 'not applicable: only scalar runs' "$tmp/demo"; then
    fail "demo --isa scalar: the quick speed check should not apply"
fi

# --------------------------------------------------------------------------------------------
# qemu: a CPU without AVX (Nehalem) must refuse --isa avx2 before running anything, run
# --isa sse2, and report sse2 as the best ISA.

# qemu_run OUT ERR ARGS...: runs qemu-x86_64 -cpu Nehalem ARGS with stdout to OUT and stderr,
# without qemu's own "TCG doesn't support requested feature" warnings, to ERR; returns its
# exit status.
qemu_run() {
    qo=$1 qe=$2
    shift 2
    qst=0
    qemu-x86_64 -cpu Nehalem "$@" >"$qo" 2>"$qe.raw" || qst=$?
    grep -v "warning: TCG doesn't support requested feature" "$qe.raw" >"$qe" || true
    return "$qst"
}

if ! command -v qemu-x86_64 >/dev/null 2>&1; then
    echo "SKIP qemu checks (qemu-x86_64 not found)"
elif [ "$(uname -m)" != x86_64 ]; then
    echo "SKIP qemu checks (host is $(uname -m), not x86_64)"
elif [ -n "${TEXGEN_CLI_SANITIZER:-}" ]; then
    # scripts/sanitize.sh: a sanitizer build's shadow memory does not work under qemu-user
    echo "SKIP qemu checks (TEXGEN_CLI_SANITIZER is set)"
else
    want_refusal='texgen: --isa avx2: this CPU does not support avx2 (best: sse2)'
    # The input is valid, would fail (exit 2) if read, and the output file must not appear.
    checks=$((checks + 1))
    st=0
    printf '0 0 0 0 0 1\nnot a vertex\n' |
        qemu_run "$tmp/q.out" "$tmp/q.err" "$T" eval --isa avx2 --tci reflection || st=$?
    if [ "$st" -ne 1 ]; then
        fail "qemu Nehalem eval --isa avx2: exit status $st, want 1 ($(cat "$tmp/q.err"))"
    elif [ "$(cat "$tmp/q.err")" != "$want_refusal" ]; then
        fail "qemu Nehalem eval --isa avx2: stderr '$(cat "$tmp/q.err")', want '$want_refusal'"
    elif [ -s "$tmp/q.out" ]; then
        fail "qemu Nehalem eval --isa avx2: wrote to stdout"
    fi
    checks=$((checks + 1))
    st=0
    qemu_run "$tmp/q.out" "$tmp/q.err" "$T" eval --isa avx2 --input "$tmp/none" \
        --output "$tmp/q.file" || st=$?
    if [ "$st" -ne 1 ] || [ "$(cat "$tmp/q.err")" != "$want_refusal" ] || [ -e "$tmp/q.file" ]; then
        fail "qemu Nehalem eval --isa avx2 --input missing: status $st, stderr '$(cat "$tmp/q.err")'"
    fi
    checks=$((checks + 1))
    st=0
    qemu_run "$tmp/q.out" "$tmp/q.err" "$T" demo --isa avx512 || st=$?
    if [ "$st" -ne 1 ] || [ -s "$tmp/q.out" ] ||
        [ "$(cat "$tmp/q.err")" != 'texgen: --isa avx512: this CPU does not support avx512 (best: sse2)' ]; then
        fail "qemu Nehalem demo --isa avx512: status $st, stderr '$(cat "$tmp/q.err")'"
    fi

    # --isa sse2 (and scalar) run there, with the native exact-tier bytes.
    V=0.8,0.1,-0.3,0,0.2,0.9,0.4,0,0.3,-0.5,0.85,0,0.5,-1,3,1
    head -n 300 "$tmp/many.txt" >"$tmp/few.txt"
    for args in "--tci spheremap --view $V" "--api gl --texgen sphere --modelview $V"; do
        # shellcheck disable=SC2086
        "$T" eval $args --isa scalar --input "$tmp/few.txt" >"$tmp/native.out"
        for i in sse2 scalar; do
            checks=$((checks + 1))
            st=0
            # shellcheck disable=SC2086
            qemu_run "$tmp/q.out" "$tmp/q.err" "$T" eval $args --isa $i --input "$tmp/few.txt" ||
                st=$?
            if [ "$st" -ne 0 ]; then
                fail "qemu Nehalem eval --isa $i: exit status $st: $(cat "$tmp/q.err")"
            elif ! cmp -s "$tmp/native.out" "$tmp/q.out"; then
                fail "qemu Nehalem eval --isa $i differs from native --isa scalar: ${args%% --*}"
            fi
        done
    done

    checks=$((checks + 1))
    st=0
    qemu_run "$tmp/q.out" "$tmp/q.err" "$T" info || st=$?
    if [ "$st" -ne 0 ]; then
        fail "qemu Nehalem info: exit status $st: $(cat "$tmp/q.err")"
    else
        grep -Eq '^Best ISA: +sse2 ' "$tmp/q.out" || fail "qemu Nehalem info: best ISA is not sse2"
        grep -Eq '^ISA in use: sse2 ' "$tmp/q.out" || [ "$TEXGEN_ISA_SET" = 1 ] ||
            fail "qemu Nehalem info: sse2 is not in use"
        for i in avx2 avx512; do
            isa_lines "$tmp/q.out" | grep -Eq "^  $i +not supported by this CPU" ||
                fail "qemu Nehalem info: $i is not 'not supported by this CPU'"
        done
    fi
fi


# texgen plan / run: a bad scene file gives path:line: reason and exit status 2, writes nothing;
# the default scene's plan names its stages; run writes the picture (a PNG) and prints the
# per-ISA table, ISAs the CPU lacks shown as skipped.
checks=$((checks + 1))
cat >"$tmp/bad.scene" <<'SCENE'
name = "bad";
camera = { frames = 2; orbit = { target = [0.0, 0.0, 0.0]; radius = 3.0; }; };
meshes = ( { name = "s"; kind = "sphere"; radius = 1.0; segments = 8; rings = 4; } );
objects = ( { name = "o"; mesh = "s"; api = "d3d";
              d3d = { tci = "no_such_mode"; }; } );
SCENE
st=0
"$T" plan "$tmp/bad.scene" >"$tmp/p.out" 2>"$tmp/p.err" || st=$?
[ "$st" -eq 2 ] || fail "plan of a bad scene: exit status $st, want 2"
grep -Eq "bad\.scene:5: .*no_such_mode" "$tmp/p.err" ||
    fail "plan of a bad scene: no file:line reason: $(cat "$tmp/p.err")"
checks=$((checks + 1))
st=0
"$T" plan >"$tmp/p.out" 2>"$tmp/p.err" || st=$?
[ "$st" -eq 0 ] || fail "plan of the default scene: exit status $st: $(cat "$tmp/p.err")"
grep -q "stages: LEGACY-sdk-spheremap-zcheck store" "$tmp/p.out" ||
    fail "plan of the default scene: the legacy loop's plan is missing"
grep -q "eye-vector, reflect, texture-matrix: the SDK mapping reads only" "$tmp/p.out" ||
    fail "plan of the default scene: no reason for the omitted stages"
# An object of two texture stages (scenes/two_stage.scene, "both"): stage 0 PASSTHRU of the
# mesh's (u, v) through a scrolling matrix, stage 1 CAMERASPACENORMAL (NORMALIZENORMALS) through
# the article's matrix. By hand: only stage 1 reads the normal, so the shared camera-space
# stages are its transform and normalization, printed once; stage 0's own are the passthru and
# its matrix, stage 1's the camera-normal vector and its matrix; the scene's decisions (memory,
# frames) concern every stage.
checks=$((checks + 1))
st=0
"$T" plan "$(dirname "$0")/../scenes/two_stage.scene" >"$tmp/p2.out" 2>"$tmp/p2.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "plan two_stage.scene: exit status $st: $(cat "$tmp/p2.err")"
else
    sed -n '/^both /,$p' "$tmp/p2.out" | grep -v '^    - ' >"$tmp/p2.both"
    cat >"$tmp/p2.want" <<'EOF2'
both (d3d, mesh ball, 2 stages, tier exact):
  shared: transform-normal normalize
  stage 0 (passthru, checker): passthru texture-matrix store
  stage 1 (cameraspacenormal, envmap): camera-normal texture-matrix store
  every stage:
EOF2
    cmp -s "$tmp/p2.want" "$tmp/p2.both" ||
        fail "plan two_stage.scene: 'both' reads '$(tr '\n' '|' <"$tmp/p2.both")'"
    # each stage's reasons under it; the frames decision once, under every stage
    sed -n '/^  stage 0 /,/^  stage 1 /p' "$tmp/p2.out" |
        grep -q '^    - transform-normal: PASSTHRU reads only the input texcoord$' ||
        fail "plan two_stage.scene: stage 0's reasons are not under it"
    [ "$(sed -n '/^both /,$p' "$tmp/p2.out" | grep -c '^    - frames: ')" -eq 1 ] &&
        sed -n '/^  every stage:/,$p' "$tmp/p2.out" | grep -q '^    - frames: static geometry' ||
        fail "plan two_stage.scene: the frames decision is not once under 'every stage'"
    # the one-stage objects print as before: "stages:" and their reasons
    grep -q '^base (d3d, mesh ball, passthru, tier exact):$' "$tmp/p2.out" &&
        grep -q '^  stages: passthru texture-matrix store$' "$tmp/p2.out" ||
        fail "plan two_stage.scene: the one-stage object 'base' is not printed as before"
fi
# run: both pictures drawn, and the two-stage object said to be left out of the per-stage
# profile (the library does not time several stages)
checks=$((checks + 1))
st=0
"$T" run "$(dirname "$0")/../scenes/two_stage.scene" --out "$tmp/two" --quiet --no-isa-table \
    >"$tmp/r2.out" 2>"$tmp/r2.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "run two_stage.scene: exit status $st: $(cat "$tmp/r2.err")"
else
    for pic in two_stage two_stage_frame0; do
        head -c 8 "$tmp/two/$pic.png" 2>/dev/null | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" ||
            fail "run two_stage.scene: $pic.png is not a PNG"
    done
    grep -q "^  both  *(2 texture stages: tg_run_soa_profile does not time several stages)$" \
        "$tmp/r2.out" || fail "run two_stage.scene: no profile note for 'both'"
fi
checks=$((checks + 1))
st=0
"$T" run --frames 3 --out "$tmp/pics" --quiet >"$tmp/r.out" 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "run of the default scene: exit status $st: $(cat "$tmp/r.err")"
else
    grep -q "^  scalar  frame" "$tmp/r.out" || fail "run: no scalar row in the per-ISA table"
    for i in sse2 avx2 avx512; do
        grep -Eq "^  $i +(frame|skipped)" "$tmp/r.out" || fail "run: no $i row (run or skipped)"
    done
    # the default picture's frame is "largest_difference": picked among the frames run
    grep -Eq "^  picture .*/sdk_vs_fixed\.png \(frame [0-2]\)$" "$tmp/r.out" ||
        fail "run --frames 3: no picture at one of frames 0-2: $(grep picture "$tmp/r.out")"
    grep -Eq "^    frame [0-2]: of frames 0 to 2, the one where panel 1 shows the most pixels" \
        "$tmp/r.out" || fail "run --frames 3: the picked frame is not explained"
fi
checks=$((checks + 1))
# a picture at a fixed frame past --frames is named as skipped, with why (issue 17, item 7)
st=0
"$T" run "$(dirname "$0")/../scenes/skinned.scene" --frames 5 --out "$tmp/pics5" --quiet \
    --no-isa-table >"$tmp/r.out" 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "run skinned.scene --frames 5: exit status $st: $(cat "$tmp/r.err")"
else
    grep -q "^  picture skinned_normalize skipped: its frame 15 was not run (frames 0 to 4 of 60 were)" \
        "$tmp/r.out" || fail "run --frames 5: the skipped picture is not named: $(cat "$tmp/r.out")"
    [ ! -e "$tmp/pics5/skinned_normalize.png" ] || fail "run --frames 5 drew frame 15's picture"
fi
checks=$((checks + 1))
st=0
"$T" run --out "$tmp/pics" --quiet --no-isa-table >"$tmp/r.out" 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "run: exit status $st: $(cat "$tmp/r.err")"
elif ! head -c 8 "$tmp/pics/sdk_vs_fixed.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a"; then
    fail "run: out/pictures/sdk_vs_fixed.png is not a PNG"
elif ls "$tmp/pics" | grep -q tmp; then
    fail "run: a temporary file was left in the picture directory"
fi
checks=$((checks + 1))
st=0
"$T" run --isa no_such_isa >"$tmp/r.out" 2>"$tmp/r.err" || st=$?
[ "$st" -eq 2 ] || fail "run --isa no_such_isa: exit status $st, want 2"

# --------------------------------------------------------------------------------------------
# --json (docs/json.md): info, plan and run print one JSON document on stdout, parsed here with
# Python's json module (meson itself needs python3); the values are checked against the text
# outputs and against expectations of their own.
SRCROOT=$(cd "$(dirname "$0")/.." && pwd -P)
# py NAME SCRIPT ARGS...: runs the Python SCRIPT (stdin) with ARGS; an assertion that fails is
# a failure named NAME with Python's message.
py() {
    name=$1
    shift
    checks=$((checks + 1))
    if ! python3 - "$@" >"$tmp/py.out" 2>&1; then
        fail "$name: $(tail -n 3 "$tmp/py.out" | tr '\n' ' ')"
    fi
}
# json_ok NAME FILE: FILE is exactly one JSON document (nothing before or after it)
json_ok() {
    py "$1: stdout is one JSON document" "$2" <<'PY'
import json, sys
json.loads(open(sys.argv[1], encoding="utf-8").read())
PY
}

# info --json against info's text (the same process state: no TEXGEN_ISA from the caller, as
# the text checks above assume where TEXGEN_ISA_SET is 0).
st=0
"$T" info --json >"$tmp/info.json" 2>"$tmp/err" || st=$?
checks=$((checks + 1))
[ "$st" -eq 0 ] && [ ! -s "$tmp/err" ] || fail "info --json: status $st, stderr '$(cat "$tmp/err")'"
json_ok "info --json" "$tmp/info.json"
py "info --json" "$tmp/info.json" "$tmp/info" "$SRCROOT" <<'PY'
import json, os, re, sys
d = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
assert d["schema_version"] == 1 and d["command"] == "info", (d["schema_version"], d["command"])
assert d["texgen_version"] == re.match(r"texgen (\S+) ", text).group(1)
isa = d["isa"]
names = [i["name"] for i in isa["list"]]
assert names == ["scalar", "sse2", "avx2", "avx512"], names
assert isa["cap"] in names and "scalar" in names
assert isa["list"][0]["supported"] and "scalar" in d["cpu"]["isas_allowed"]
assert isa["active"] == re.search(r"^ISA in use: (\S+) ", text, re.M).group(1)
assert isa["best"] == re.search(r"^Best ISA: +(\S+) ", text, re.M).group(1)
assert isa["cap"] == re.search(r"^ISA cap: +(\S+) ", text, re.M).group(1)
for i in isa["list"]:
    line = re.search(r"^  %s +(.*?)  " % i["name"], text, re.M).group(1).strip()
    assert line == i["status"], (i["name"], line, i["status"])
    assert i["in_use"] == (i["name"] == isa["active"]), i
    assert i["value"] == names.index(i["name"])
# the CPU features: present and absent as the text lists them ("none" for an empty list),
# together every name once, and the flags word as printed
present = re.search(r"^  present: (.*)$", text, re.M).group(1).split()
absent = re.search(r"^  absent: (.*)$", text, re.M).group(1).split()
assert d["cpu"]["present"] == ([] if present == ["none"] else present), (present, d["cpu"])
assert d["cpu"]["absent"] == ([] if absent == ["none"] else absent), (absent, d["cpu"])
assert len(set(d["cpu"]["present"] + d["cpu"]["absent"])) == 11
assert d["cpu"]["flags"] == int(re.search(r"tg_cpu_flags = (0x[0-9a-f]+)", text).group(1), 16)
assert d["cpu"]["isas_allowed"] == re.search(r"ISAs the CPU and OS allow: (.*)$", text, re.M).group(1).split()
# modes, policies, defaults
assert [t["name"] for t in d["tiers"]] == ["exact", "fast", "approx", "precise"]
assert {"name": "sdk-spheremap", "value": 0x7f010000} .items() <= [t for t in d["d3d_tci"] if t["name"] == "sdk-spheremap"][0].items()
assert [p["option"] for p in d["policies"]] == ["spheremap", "nonlocal", "count1", "blend-normal", "singular", "position", "projected-policy"]
sp = d["policies"][0]
assert sp["default_d3d"] == "lh-mirror" and sp["default_gl"] is None and sp["d3d_only"], sp
sg = d["policies"][4]
assert sg["d3d_only"] is False and sg["default_gl"] is not None, sg
# the kernels: each mode's exact-tier stages as the Kernels section prints them
kern = text[text.index("Kernels"):].splitlines()[1:]
rows = {}
for line in kern:
    if line.startswith("  ") and len(line) > 29 and line[2] != " ":
        rows[line[2:28].strip()] = line[29:]
assert len(d["kernels"]) == len(rows) and len(rows) > 10, (len(d["kernels"]), len(rows))
for k in d["kernels"]:
    exact = k["plans"][0]
    assert exact["tier"] == "exact" and exact["error"] is None, k
    assert " ".join(exact["stages"]) == rows[k["mode"]], (k["mode"], exact["stages"], rows[k["mode"]])
    assert exact["stages"][-1] == "store"
# the data directory of this uninstalled build: its source tree
dd = d["data_dir"]
assert os.path.realpath(dd["path"]) == sys.argv[3], dd
assert dd["found_as"] == "the source tree of this uninstalled build", dd
PY
# info: the CPU feature lines are never empty ("none" when nothing is absent).
checks=$((checks + 1))
grep -Eq '^  present: [a-z0-9]' "$tmp/info" && grep -Eq '^  absent: [a-z0-9]' "$tmp/info" ||
    fail "info: an empty present: or absent: line: $(grep -E '^  (present|absent):' "$tmp/info" | tr '\n' '|')"
grep -q "^Data directory: $SRCROOT (the source tree of this uninstalled build)$" "$tmp/info" ||
    fail "info: no 'Data directory: $SRCROOT' line"
# A cap: the JSON says it, the environment as set, and the ISAs above it.
TEXGEN_ISA=scalar "$T" info --json >"$tmp/info.cap.json" 2>"$tmp/err" || fail "info --json with TEXGEN_ISA=scalar failed"
py "info --json with TEXGEN_ISA=scalar" "$tmp/info.cap.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))["isa"]
assert d["cap"] == "scalar" and d["active"] == "scalar", d
assert d["texgen_isa_env"] == "scalar" and d["texgen_isa_env_valid"] is True, d
for i in d["list"][1:]:
    assert i["above_cap"] == i["supported"] and not i["in_use"], i
PY
TEXGEN_ISA=foo "$T" info --json 2>/dev/null >"$tmp/info.foo.json" || fail "info --json with TEXGEN_ISA=foo failed"
py "info --json with TEXGEN_ISA=foo" "$tmp/info.foo.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))["isa"]
assert d["texgen_isa_env"] == "foo" and d["texgen_isa_env_valid"] is False and d["cap"] == "avx512", d
PY

# plan --json: the default scene's plans equal the text output's, object by object.
# plan_text.py: the objects of a plan text output, to compare with the JSON's.
"$T" plan >"$tmp/plan.txt" 2>"$tmp/err" || fail "plan failed: $(cat "$tmp/err")"
"$T" plan --json >"$tmp/plan.json" 2>"$tmp/err" || fail "plan --json failed: $(cat "$tmp/err")"
json_ok "plan --json" "$tmp/plan.json"
cat >"$tmp/plan_text.py" <<'PY'
import re
def parse(text):
    """The objects of a plan text (sc_plan_print): name, api, mesh, mode, tier, stages, reasons."""
    objs = []
    for line in text.splitlines():
        m = re.match(r"^(\S.*) \((d3d|gl), mesh (.*), (\S+), tier (\S+)\):$", line)
        if m:
            objs.append({"name": m.group(1), "api": m.group(2), "mesh": m.group(3),
                         "mode": m.group(4), "tier": m.group(5), "stages": None, "reasons": []})
        elif line.startswith("  stages: "):
            objs[-1]["stages"] = line[len("  stages: "):].split(" ")
        elif line.startswith("    - "):
            objs[-1]["reasons"].append(line[len("    - "):])
    return objs
def same(objs, text_objs):
    assert len(objs) == len(text_objs) > 0, (len(objs), len(text_objs))
    for o, t in zip(objs, text_objs):
        for k in t:
            assert o[k] == t[k], (o["name"], k, o[k], t[k])
PY
py "plan --json equals the text" "$tmp/plan.json" "$tmp/plan.txt" "$tmp" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[3])
import plan_text
d = json.load(open(sys.argv[1]))
assert d["schema_version"] == 1 and d["command"] == "plan" and d["frame"] == 0, d["command"]
sc = d["scene"]
first = open(sys.argv[2]).readline()
assert first.startswith("scene %s (%s): %d objects, %d frames;" % (sc["name"], sc["path"], sc["objects"], sc["frames"])), (first, sc)
assert sc["name"] == "teapot" and sc["frames"] == 60 and sc["objects"] == len(d["objects"]) == 2, sc
plan_text.same(d["objects"], plan_text.parse(open(sys.argv[2]).read()))
o = d["objects"][0]
assert o["name"] == "teapot_sdk" and o["stages"] == ["LEGACY-sdk-spheremap-zcheck", "store"], o
assert o["placement"] == "video" and o["readback"] is True and o["write_combined"] is True, o
assert o["geometry"] == "static" and o["skip_unchanged"] is True and o["gl_texgen"] is None, o
assert d["objects"][1]["placement"] == "system" and d["objects"][1]["readback"] is False
PY
# A GL scene's modes, and another frame.
"$T" plan "$SRCROOT/scenes/gl_sphere.scene" --frame 1 --json >"$tmp/plan_gl.json" 2>"$tmp/err" ||
    fail "plan gl_sphere --json failed: $(cat "$tmp/err")"
"$T" plan "$SRCROOT/scenes/gl_sphere.scene" --frame 1 >"$tmp/plan_gl.txt" 2>&1 || true
py "plan --json of a GL scene at frame 1" "$tmp/plan_gl.json" "$tmp/plan_gl.txt" "$tmp" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[3])
import plan_text
d = json.load(open(sys.argv[1]))
assert d["frame"] == 1
plan_text.same(d["objects"], plan_text.parse(open(sys.argv[2]).read()))
gl = [o for o in d["objects"] if o["api"] == "gl"]
assert gl and all(o["mode"] == "texgen" and len(o["gl_texgen"]) == 4 for o in gl), gl
assert all(m in ("none", "eye_linear", "object_linear", "sphere_map", "normal_map", "reflection_map") for o in gl for m in o["gl_texgen"])
PY
# plan --json of an object of two texture stages (the text checked above, in "$tmp/p2.out"):
# the shared stages and each stage's own, as the text prints them.
"$T" plan "$SRCROOT/scenes/two_stage.scene" --json >"$tmp/p2.json" 2>"$tmp/err" ||
    fail "plan two_stage.scene --json: $(cat "$tmp/err")"
py "plan --json of two texture stages" "$tmp/p2.json" "$tmp/p2.out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
o = {x["name"]: x for x in d["objects"]}
b, base = o["both"], o["base"]
assert b["shared_stages"] == ["transform-normal", "normalize"], b["shared_stages"]
ts = b["texture_stages"]
assert [t["index"] for t in ts] == [0, 1], ts
assert [t["mode"] for t in ts] == ["passthru", "cameraspacenormal"], ts
assert [t["image"] for t in ts] == ["checker", "envmap"], ts
assert ts[0]["stages"] == ["passthru", "texture-matrix", "store"], ts[0]
assert ts[1]["stages"] == ["camera-normal", "texture-matrix", "store"], ts[1]
assert [t["out_count"] for t in ts] == [2, 2] and b["out_count"] == 2, ts
assert "transform-normal: PASSTHRU reads only the input texcoord" in ts[0]["reasons"], ts[0]
# mode and gl_texgen are stage 0's; stages is the library's whole description
assert b["mode"] == "passthru" and b["gl_texgen"] is None, b
assert " ".join(b["stages"]).startswith("shared: transform-normal normalize | stage 0: "), b["stages"]
# reasons: every "- " line of the object's block, in order
block = text[text.index("\nboth ") + 1:]
assert b["reasons"] == [l[6:] for l in block.splitlines() if l.startswith("    - ")], b["reasons"]
# an object of one stage: shared_stages null, one texture stage with the whole plan
assert base["shared_stages"] is None and len(base["texture_stages"]) == 1, base
assert base["texture_stages"][0]["stages"] == base["stages"], base
PY
# Strings are escaped: a scene name with a quote, a backslash, a byte that is not UTF-8 (U+FFFD)
# and an e-acute; a description with a tab, a newline and a control character; an object name
# with a quote and a backslash; a file name with a quote and a backslash.
odd="$tmp/od\"d\\name.scene"
cat >"$odd" <<'SCENE'
name = "q\"uo\\te \xff\xc3\xa9";
description = "tab\there\nnewline\x01ctl";
camera = { frames = 3; orbit = { target = [0.0, 0.0, 0.0]; radius = 3.0; }; };
meshes = ( { name = "s"; kind = "sphere"; radius = 1.0; segments = 8; rings = 4; } );
objects = ( { name = "o\"b\\j"; mesh = "s"; api = "d3d"; d3d = { tci = "spheremap"; }; } );
SCENE
for cmd in plan run; do
    st=0
    if [ "$cmd" = plan ]; then
        "$T" plan "$odd" --json >"$tmp/odd.json" 2>"$tmp/err" || st=$?
    else
        "$T" run "$odd" --json --no-pictures --no-isa-table >"$tmp/odd.json" 2>"$tmp/err" || st=$?
    fi
    checks=$((checks + 1))
    [ "$st" -eq 0 ] || fail "$cmd --json of a scene with odd names: status $st: $(cat "$tmp/err")"
    py "$cmd --json escapes strings" "$tmp/odd.json" "$odd" <<'PY'
import json, sys
raw = open(sys.argv[1], "rb").read()
assert all(b >= 0x20 or b == 0x0a for b in raw), "a raw control character in the output"
d = json.loads(raw.decode("utf-8"))
sc = d["scene"]
assert sc["name"] == 'q"uo\\te \ufffd\u00e9', repr(sc["name"])
assert sc["description"] == "tab\there\nnewline\x01ctl", repr(sc["description"])
assert sc["path"] == sys.argv[2], repr(sc["path"])
objs = d["objects"] if d["command"] == "plan" else d["plan"]
assert objs[0]["name"] == 'o"b\\j', repr(objs[0]["name"])
if d["command"] == "run":
    assert d["objects"][0]["name"] == 'o"b\\j'
PY
done

# run --json: stdout is the document alone; its numbers match the run's own relations.
st=0
"$T" run --json --frames 3 --out "$tmp/jpics" >"$tmp/run.json" 2>"$tmp/err" || st=$?
checks=$((checks + 1))
[ "$st" -eq 0 ] || fail "run --json --frames 3: status $st: $(cat "$tmp/err")"
json_ok "run --json" "$tmp/run.json"
py "run --json" "$tmp/run.json" "$tmp/info.json" "$tmp/plan.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
info = json.load(open(sys.argv[2]))
plan = json.load(open(sys.argv[3]))
assert d["schema_version"] == 1 and d["command"] == "run"
assert d["frames_run"] == 3 and d["scene"]["frames"] == 60, (d["frames_run"], d["scene"])
assert d["isa"] == info["isa"]["active"] and d["isa_forced"] is False and d["tier"] is None
assert d["plan_frame"] == 0 and d["plan"] == plan["objects"], "the run's plan is not plan --json's"
assert d["frame_time_median_ns"] > 0
assert [o["name"] for o in d["objects"]] == ["teapot_sdk", "teapot_fixed"]
for o in d["objects"]:
    assert o["runs"] + o["skips"] == 3 and o["runs"] >= 1, o
    assert o["vertices"] > 0 and isinstance(o["vertices"], int), o
    for k in ("plan_ns", "texgen_ns", "memsim_ns"):
        assert isinstance(o[k], (int, float)) and o[k] >= 0, (k, o)
    assert o["texgen_ns"] > 0 and o["plan_ns"] > 0, o
    nsv = o["texgen_ns"] / (o["runs"] * o["vertices"])
    assert abs(o["texgen_ns_per_vertex"] - nsv) <= 1e-9 * nsv, (o, nsv)
# the SDK loop's object flushes its normals (video memory): memory simulation costs time
assert d["objects"][0]["memsim_ns"] > 0, d["objects"][0]
sp = d["stage_profile"]
assert sp["frame"] == 2 and [o["name"] for o in sp["objects"]] == ["teapot_sdk", "teapot_fixed"], sp
for o, p in zip(sp["objects"], plan["objects"]):
    steps = [s["name"] for s in o["steps"]]
    assert steps == ["load"] + p["stages"], (steps, p["stages"])
    assert all(s["ns_per_vertex"] > 0 for s in o["steps"]), o
isas = d["per_isa"]
assert [i["isa"] for i in isas] == ["scalar", "sse2", "avx2", "avx512"], isas
for i, inf in zip(isas, info["isa"]["list"]):
    assert i["supported"] == inf["supported"], (i, inf)
    if i["supported"]:
        assert i["frame_time_median_ns"] > 0 and i["texgen_ns_per_vertex_median"] > 0, i
        want = isas[0]["texgen_ns_per_vertex_median"] / i["texgen_ns_per_vertex_median"]
        assert abs(i["speedup_vs_scalar"] - want) <= 1e-9 * want, (i, want)
    else:
        assert i["frame_time_median_ns"] is None and i["speedup_vs_scalar"] is None, i
assert isas[0]["speedup_vs_scalar"] == 1
# pictures: only of frames that were run, each the PNG written
assert d["pictures_dir"] == sys.argv[1].rsplit("/", 1)[0] + "/jpics", d["pictures_dir"]
for p in d["pictures"]:
    assert 0 <= p["frame"] < 3 and p["path"] == d["pictures_dir"] + "/" + p["name"] + ".png", p
    assert open(p["path"], "rb").read(8) == b"\x89PNG\r\n\x1a\n", p
    assert p["frame_pick"] in ("fixed", "largest_difference"), p
    assert (p["differing_pixels"] is None) == (p["frame_pick"] == "fixed"), p
assert d["pictures_skipped"] == [], d["pictures_skipped"]
PY
# A picture at a fixed frame past --frames: named in pictures_skipped (and on stderr only).
st=0
"$T" run "$SRCROOT/scenes/gl_sphere.scene" --json --frames 1 --no-isa-table --out "$tmp/jpics" \
    >"$tmp/run_skip.json" 2>"$tmp/err" || st=$?
checks=$((checks + 1))
[ "$st" -eq 0 ] && grep -q "^  picture gl_texgen skipped: its frame 24 was not run" "$tmp/err" ||
    fail "run --json --frames 1 of gl_sphere: status $st, stderr '$(cat "$tmp/err")'"
json_ok "run --json with a picture skipped" "$tmp/run_skip.json"
# (gl_sphere.scene's picture gl_texgen is at frame = 24)
py "run --json with a picture skipped" "$tmp/run_skip.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["pictures"] == [] and [(p["name"], p["frame"]) for p in d["pictures_skipped"]] == [("gl_texgen", 24)], d
PY
# The whole scene: the picture is in the JSON (not on stdout beside it), and is the PNG written.
st=0
"$T" run --json --quiet --no-isa-table --out "$tmp/jpics" >"$tmp/run_full.json" 2>"$tmp/err" || st=$?
checks=$((checks + 1))
[ "$st" -eq 0 ] || fail "run --json: status $st: $(cat "$tmp/err")"
json_ok "run --json (all frames)" "$tmp/run_full.json"
py "run --json (all frames)" "$tmp/run_full.json" "$tmp/jpics" <<'PY'
import json, os, sys
d = json.load(open(sys.argv[1]))
assert d["frames_run"] == 60 and d["per_isa"] is None, (d["frames_run"], d["per_isa"])
assert all(o["runs"] + o["skips"] == 60 for o in d["objects"]), d["objects"]
pics = d["pictures"]
assert [p["name"] for p in pics] == ["sdk_vs_fixed"], pics
p = pics[0]
assert p["path"] == sys.argv[2] + "/sdk_vs_fixed.png" and 0 <= p["frame"] < 60, p
assert open(p["path"], "rb").read(8) == b"\x89PNG\r\n\x1a\n"
PY
# --isa: the ISA forced, no per-ISA table; --no-pictures: no picture folder.
"$T" run --json --frames 2 --isa scalar --no-pictures >"$tmp/run_scalar.json" 2>"$tmp/err" ||
    fail "run --json --isa scalar: $(cat "$tmp/err")"
py "run --json --isa scalar" "$tmp/run_scalar.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["isa"] == "scalar" and d["isa_forced"] is True and d["per_isa"] is None, d
assert d["pictures_dir"] is None and d["pictures"] == []
PY

# --tier: the plan printed, the JSON and the runs say the tier that runs.
st=0
"$T" run --tier fast --frames 2 --no-pictures --no-isa-table --quiet >"$tmp/run_fast.txt" 2>"$tmp/err" || st=$?
checks=$((checks + 1))
if [ "$st" -ne 0 ]; then
    fail "run --tier fast: status $st: $(cat "$tmp/err")"
elif grep -q "tier exact" "$tmp/run_fast.txt" || [ "$(grep -c ', tier fast):$' "$tmp/run_fast.txt")" -ne 2 ]; then
    fail "run --tier fast: the plan does not say tier fast for both objects: $(grep 'tier' "$tmp/run_fast.txt" | tr '\n' '|')"
elif ! grep -Eq '^run on (scalar|sse2|avx2|avx512), tier fast:$' "$tmp/run_fast.txt"; then
    fail "run --tier fast: no 'run on ISA, tier fast:' line"
fi
checks=$((checks + 1))
"$T" run --frames 2 --no-pictures --no-isa-table --quiet 2>/dev/null | grep -Eq "^run on [a-z0-9]+, each object's tier:$" ||
    fail "run without --tier: no 'run on ISA, each object's tier:' line"
"$T" run --json --tier approx --frames 2 --no-pictures --no-isa-table >"$tmp/run_approx.json" 2>"$tmp/err" ||
    fail "run --json --tier approx: $(cat "$tmp/err")"
py "run --json --tier approx" "$tmp/run_approx.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["tier"] == "approx" and [o["tier"] for o in d["plan"]] == ["approx", "approx"], (d["tier"], d["plan"])
PY

# The per-ISA table's ns/vertex is the median over the frames of each frame's texgen time over
# its vertices, not the total over the frames' vertices (which one preempted frame dominates).
# Checked without timing anything: a large static object (run once, at frame 0) beside a small
# dynamic one (every frame), so every one of the 21 frames runs vertices; the JSON's per-frame
# figures are 21, and the reported median is Python's statistics.median of them on every ISA.
mkscene() { # mkscene FILE
    {
        echo 'name = "median"; camera = { frames = 21; orbit = { target = [0.0, 0.0, 0.0]; radius = 4.0; }; };'
        echo 'meshes = ( { name = "big"; kind = "sphere"; radius = 1.0; segments = 700; rings = 350; },'
        echo '           { name = "small"; kind = "sphere"; radius = 1.0; segments = 64; rings = 32; } );'
        echo 'objects = ('
        echo '  { name = "big"; mesh = "big"; api = "d3d"; geometry = "static";
      d3d = { tci = "spheremap"; normalize_normals = true; ttff = 4; projected = true; };
      texture = ( { op = "ellipse"; sx = 0.9; sy = 0.8; } ); },'
        echo '  { name = "small"; mesh = "small"; api = "d3d"; geometry = "dynamic"; d3d = { tci = "passthru"; }; } );'
    } >"$1"
}
mkscene "$tmp/median_big.scene"
st=0
"$T" run "$tmp/median_big.scene" --json --no-pictures >"$tmp/median_big.json" 2>"$tmp/err" || st=$?
checks=$((checks + 1))
if [ "$st" -ne 0 ]; then
    fail "run of the median scene: status $st: $(cat "$tmp/err")"
else
    py "per-ISA ns/vertex is a median over the frames" "$tmp/median_big.json" <<'PY'
import json, statistics, sys
big = json.load(open(sys.argv[1]))
assert [o["runs"] for o in big["objects"]] == [1, 21], big["objects"]
n = 0
for b in big["per_isa"]:
    if not b["supported"]:
        assert b["texgen_ns_per_vertex_frames"] is None, b
        continue
    fr = b["texgen_ns_per_vertex_frames"]
    assert len(fr) == 21 and all(x > 0 for x in fr), (b["isa"], fr)
    med = statistics.median(fr)
    assert b["texgen_ns_per_vertex_median"] == med, (b["isa"], b["texgen_ns_per_vertex_median"], med)
    n += 1
assert n >= 1
# the main run's per-object figures are totals over vertices: the big object's own is its one run
o = big["objects"][0]
assert abs(o["texgen_ns_per_vertex"] - o["texgen_ns"] / o["vertices"]) <= 1e-9 * o["texgen_ns_per_vertex"]
PY
fi
# The text table of the same scene: every ISA run shows a speedup above 0.0x.
checks=$((checks + 1))
"$T" run "$tmp/median_big.scene" --no-pictures --quiet >"$tmp/median_big.txt" 2>"$tmp/err" ||
    fail "run of the median scene (text): $(cat "$tmp/err")"
[ "$(grep -c '^  scalar  frame .* 1\.0x scalar$' "$tmp/median_big.txt")" -eq 1 ] &&
    ! grep -q ' 0\.0x scalar$' "$tmp/median_big.txt" ||
    fail "run: the per-ISA table: $(grep 'x scalar$' "$tmp/median_big.txt" | tr '\n' '|')"

# expect_exit NAME WANT_STATUS 'STDERR PATTERN' CMD...: the status, the message (grep -E), and
# nothing on stdout.
expect_exit() {
    name=$1 want=$2 pattern=$3
    shift 3
    checks=$((checks + 1))
    st=0
    "$@" >"$tmp/x.out" 2>"$tmp/x.err" </dev/null || st=$?
    if [ "$st" -ne "$want" ]; then
        fail "$name: exit status $st, want $want ($(cat "$tmp/x.err"))"
    elif ! grep -Eq -- "$pattern" "$tmp/x.err"; then
        fail "$name: stderr '$(cat "$tmp/x.err")' does not match '$pattern'"
    elif [ -s "$tmp/x.out" ]; then
        fail "$name: wrote to stdout: $(head -c 200 "$tmp/x.out")"
    fi
}
# --json errors: the message on stderr in one line, the exit status of the text mode, nothing
# on stdout.
expect_exit_json() {
    expect_exit "$@"
    [ "$(wc -l <"$tmp/x.err")" -le 1 ] || fail "$1: stderr is more than one line: '$(cat "$tmp/x.err")'"
}
expect_exit_json "plan --json of a bad scene" 2 "bad\.scene:5: .*no_such_mode" "$T" plan "$tmp/bad.scene" --json
expect_exit_json "run --json of a bad scene" 2 "bad\.scene:5: .*no_such_mode" "$T" run "$tmp/bad.scene" --json
checks=$((checks + 1))
st=0
"$T" info --json x >"$tmp/x.out" 2>"$tmp/x.err" || st=$?
[ "$st" -eq 2 ] && [ ! -s "$tmp/x.out" ] && grep -q "^texgen info: unexpected argument 'x'$" "$tmp/x.err" ||
    fail "info --json x: status $st, stderr '$(cat "$tmp/x.err")'"
expect_exit_json "run --json, --out under a file" 1 "^texgen: --out .*: Not a directory" \
    "$T" run --json --frames 2 --out "$tmp/bad.scene/pics"
# a PNG write that fails halfway: the run fails and stdout stays empty (the document is only
# printed once complete)
checks=$((checks + 1))
st=0
sh -c 'trap "" XFSZ; ulimit -f 16; exec "$@"' sh "$T" run --json --quiet --no-isa-table \
    --out "$tmp/json_small_pics" >"$tmp/x.out" 2>"$tmp/x.err" || st=$?
[ "$st" -eq 1 ] && [ ! -s "$tmp/x.out" ] ||
    fail "run --json, PNG write fails: status $st, $(wc -c <"$tmp/x.out") bytes on stdout ($(cat "$tmp/x.err"))"

# --------------------------------------------------------------------------------------------
# Errors (README "Errors"): what the tool prints and exits with for each kind of bad input.


# Bad options and arguments: status 2, "texgen CMD: reason" and a pointer to --help.
expect_exit "unknown command" 2 "^texgen: unknown command 'frobnicate'" "$T" frobnicate
expect_exit "eval: unknown option" 2 "^texgen eval: unknown option '--bogus'" "$T" eval --bogus
expect_exit "eval: bad mode" 2 "^texgen eval: --tci: unknown mode 'nosuch'" "$T" eval --tci nosuch
expect_exit "eval: unknown --isa name" 2 "^texgen eval: --isa: unknown ISA 'mmx'" "$T" eval --isa mmx
expect_exit "run: bad number" 2 "^texgen run: --frames needs a number, got 'abc'" \
    "$T" run --frames abc
expect_exit "plan: extra argument" 2 "^texgen plan: unexpected argument 'b'" "$T" plan a b
expect_exit "demo: unknown option" 2 "^texgen demo: unknown option '--bogus'" "$T" demo --bogus
expect_exit "info: extra argument" 2 "Try 'texgen info --help'" "$T" info extra
# A state the library rejects (TG_ERR_STATE / _ENUM / _MATRIX / _COMPONENTS) is bad input too;
# the message names the field and its value (tg_state_check).
expect_exit "eval: invalid state" 2 \
    "^texgen: invalid state: vertex_blend: stage\[0\]'s TCI SDK_SPHEREMAP takes no vertex blending, got 1 weight$" \
    "$T" eval --tci sdk-spheremap --vertex-blend 1
expect_exit "eval: invalid GL state" 2 \
    "^texgen: invalid state: stage\[0\]\.gl_texgen\[2\] \(R\): SPHERE_MAP is only valid for S and T$" \
    "$T" eval --api gl --texgen-r sphere
expect_exit "eval: invalid SDK state" 2 \
    "^texgen: invalid state: stage\[0\]\.ttff: TCI SDK_SPHEREMAP takes no texture transform \(DISABLE\), got COUNT2$" \
    "$T" eval --tci sdk-spheremap --ttff count2
expect_exit "eval: world*view overflows" 2 \
    "^texgen: invalid state: world\[0\] \* view: the product overflows float$" \
    "$T" eval --world 1e30,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1 --view 1e30,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1

# Bad input lines of texgen eval: "NAME:LINE: reason" (NAME is the --input file or <stdin>),
# status 2, nothing written.
printf '0 0 0 0 0 1\n\n1 2 3\n' >"$tmp/bad_in.txt"
expect_exit "eval: bad line in a file" 2 "^texgen: .*bad_in\.txt:3: expected 6 numbers \(x y z nx ny nz\), got 3$" \
    "$T" eval --input "$tmp/bad_in.txt"
eval_fails "non-finite number" '0 0 0 0 0 1\n1 2 3 4 5 inf\n' "^texgen: <stdin>:2: 'inf' is not finite" \
    --tci normal
awk 'BEGIN { printf "0 0 0 0 0 1\n"; for (i = 0; i < 5000; i++) printf " "; printf "0 0 0 0 0 1\n" }' \
    >"$tmp/long_line.txt"
checks=$((checks + 1))
st=0
"$T" eval --input "$tmp/long_line.txt" >"$tmp/got" 2>"$tmp/err" || st=$?
{ [ "$st" -eq 2 ] && [ ! -s "$tmp/got" ] && grep -q "long_line.txt:2: line longer than 4096 characters" "$tmp/err"; } ||
    fail "eval: line too long: status $st, stderr '$(cat "$tmp/err")'"
eval_fails "NUL byte" '0 0 0 0 0 1\n0 0 \0000 0 0 1\n' '^texgen: <stdin>:2: NUL byte in line' --tci normal
expect_exit "eval: missing input file" 2 "^texgen: $tmp/none: No such file or directory" \
    "$T" eval --input "$tmp/none"

# --output is staged beside the target and renamed at the end: an error in the input after
# more than a chunk (4096 vertices) of output leaves no file (and no temporary file), and an
# existing file keeps its content.
awk 'BEGIN { for (i = 0; i < 6000; i++) print "0 0 -1 0 0 1"; print "0 0 -1 0 0 x" }' >"$tmp/late_bad.txt"
mkdir "$tmp/outdir"
expect_exit "eval --output, bad line 6001" 2 "late_bad\.txt:6001: 'x' is not a number" \
    "$T" eval --input "$tmp/late_bad.txt" --output "$tmp/outdir/new.txt"
checks=$((checks + 1))
[ -z "$(ls -A "$tmp/outdir")" ] || fail "eval --output, bad line 6001: left $(ls -A "$tmp/outdir")"
echo "old content" >"$tmp/outdir/old.txt"
expect_exit "eval --output over a file, bad line 6001" 2 "late_bad\.txt:6001:" \
    "$T" eval --input "$tmp/late_bad.txt" --output "$tmp/outdir/old.txt"
checks=$((checks + 1))
{ [ "$(cat "$tmp/outdir/old.txt")" = "old content" ] && [ "$(ls -A "$tmp/outdir")" = old.txt ]; } ||
    fail "eval --output over a file, bad line: file changed or temporary left: $(ls -A "$tmp/outdir")"
# Output that cannot be written: status 1 ("library or system failures"), nothing left behind.
expect_exit "eval --output in a missing directory" 1 \
    "^texgen: $tmp/no_dir/o\.txt: cannot create a temporary file beside it: No such file or directory" \
    "$T" eval --input "$tmp/many.txt" --output "$tmp/no_dir/o.txt"
# A write failure halfway (file size limit, SIGXFSZ ignored so that write fails with EFBIG).
checks=$((checks + 1))
st=0
sh -c 'trap "" XFSZ; ulimit -f 64; exec "$@"' sh "$T" eval --input "$tmp/many.txt" \
    --output "$tmp/outdir/big.txt" >"$tmp/got" 2>"$tmp/err" || st=$?
if [ "$st" -ne 1 ] || ! grep -q "^texgen: " "$tmp/err"; then
    fail "eval --output, write fails halfway: status $st, want 1 ($(cat "$tmp/err"))"
elif [ "$(ls -A "$tmp/outdir")" != old.txt ]; then
    fail "eval --output, write fails halfway: left $(ls -A "$tmp/outdir")"
fi
# The same to stdout (staged in a temporary file): status 1, nothing on stdout.
checks=$((checks + 1))
st=0
sh -c 'trap "" XFSZ; ulimit -f 64; exec "$@"' sh "$T" eval --input "$tmp/many.txt" \
    >"$tmp/got" 2>"$tmp/err" || st=$?
if [ "$st" -ne 1 ] || [ -s "$tmp/got" ]; then
    fail "eval to stdout, staging fails: status $st, $(wc -c <"$tmp/got") bytes on stdout ($(cat "$tmp/err"))"
fi

# Bounded memory: eval reads and evaluates in chunks of 4096 vertices and stages its output in a
# file, so 1M vertices (30 MB of text, 24 MB as floats) run within a 20 MB address space.
# (Not in sanitizer builds: their shadow memory reservation exceeds any ulimit -v.)
if [ -z "${TEXGEN_CLI_SANITIZER:-}" ]; then
    checks=$((checks + 1))
    st=0
    lines=$(awk 'BEGIN { for (i = 0; i < 1000000; i++) printf "%d 0.5 -1 0.6 0 0.8\n", i % 97 }' |
        sh -c 'ulimit -v 20000; exec "$@"' sh "$T" eval --tci reflection 2>"$tmp/err" | wc -l) || st=$?
    [ "$st" -eq 0 ] && [ "$lines" -eq 1000000 ] ||
        fail "eval of 1M vertices under ulimit -v 20000: $lines lines, status $st ($(cat "$tmp/err"))"
fi

# Scenes: a bad scene file is "path:line: reason" with status 2 for run as for plan, and run
# writes nothing; a scene file that cannot be read is "path:0: reason", status 2.
checks=$((checks + 1))
st=0
"$T" run "$tmp/bad.scene" --out "$tmp/bad_pics" >"$tmp/r.out" 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 2 ] || ! grep -Eq "^texgen run: .*bad\.scene:5: .*no_such_mode" "$tmp/r.err"; then
    fail "run of a bad scene: status $st, stderr '$(cat "$tmp/r.err")'"
elif [ -e "$tmp/bad_pics" ] || [ -s "$tmp/r.out" ]; then
    fail "run of a bad scene: wrote output"
fi
expect_exit "plan of a missing scene file" 2 "^texgen plan: $tmp/none\.scene:0: cannot read scene file" \
    "$T" plan "$tmp/none.scene"
# plan --frame: the last frame of the default scene (60 frames) is planned; one past it is
# refused with the scene's real frame count.
checks=$((checks + 1))
st=0
"$T" plan --frame 59 >"$tmp/p.out" 2>"$tmp/p.err" || st=$?
{ [ "$st" -eq 0 ] && grep -q ": 2 objects, 60 frames; plans at frame 59$" "$tmp/p.out"; } ||
    fail "plan --frame 59: status $st, '$(head -n 1 "$tmp/p.out")' $(cat "$tmp/p.err")"
expect_exit "plan --frame past the last frame" 2 \
    "^texgen plan: --frame 60: the scene has 60 frames \(0 to 59\)$" "$T" plan --frame 60
# A scene path that cannot be read says why (errno's text), a directory included; a scene piped
# in (/dev/stdin) is read, and an integer beyond 32 bits is reported as written (libconfig 1.5
# reads 4294967298 as 2, which would pass the range check).
expect_exit "plan of a directory" 2 "^texgen plan: $tmp:0: cannot read scene file: Is a directory$" \
    "$T" plan "$tmp"
cat >"$tmp/wrap.scene" <<'SCENE'
name = "wrap";
camera = { frames = 4294967298; orbit = { target = [0.0, 0.0, 0.0]; radius = 3.0; }; };
meshes = ( { name = "s"; kind = "sphere"; radius = 1.0; segments = 8; rings = 4; } );
objects = ( { name = "o"; mesh = "s"; api = "d3d"; d3d = { tci = "spheremap"; }; } );
SCENE
checks=$((checks + 1))
st=0
cat "$tmp/wrap.scene" | "$T" plan /dev/stdin >"$tmp/p.out" 2>"$tmp/p.err" || st=$?
{ [ "$st" -eq 2 ] && [ ! -s "$tmp/p.out" ] &&
    grep -q "^texgen plan: /dev/stdin:2: frames = 4294967298 is out of range \[1, 100000\]$" "$tmp/p.err"; } ||
    fail "plan of a piped scene with frames beyond 32 bits: status $st, stderr '$(cat "$tmp/p.err")'"
# An OBJ file over 256 MiB (sparse) is refused by its size before anything is parsed: the scene
# file itself is valid (plan works), run stops at loading the mesh, status 2 (bad input).
truncate -s 300M "$tmp/huge.obj" 2>/dev/null || dd if=/dev/zero of="$tmp/huge.obj" bs=1 count=0 seek=300M 2>/dev/null
cat >"$tmp/huge.scene" <<'SCENE'
name = "huge";
camera = { frames = 2; orbit = { target = [0.0, 0.0, 0.0]; radius = 5.0; }; };
meshes = ( { name = "model"; kind = "obj"; path = "huge.obj"; } );
objects = ( { name = "a"; mesh = "model"; api = "d3d"; d3d = { tci = "spheremap"; }; } );
SCENE
checks=$((checks + 1))
st=0
"$T" run "$tmp/huge.scene" --out "$tmp/huge_pics" --quiet >"$tmp/r.out" 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 2 ] ||
    ! grep -q "huge\.scene:3: mesh model: .*huge\.obj: file is 314572800 bytes, larger than the limit of 268435456 bytes" "$tmp/r.err"; then
    fail "run with a 300 MB OBJ: status $st, stderr '$(cat "$tmp/r.err")'"
fi
rm -f "$tmp/huge.obj"
# Pictures: --out that cannot be a directory is status 1; a PNG whose writing fails halfway
# (file size limit) is status 1 and leaves neither the picture nor its temporary file.
: >"$tmp/a_file"
checks=$((checks + 1))
st=0
"$T" run --frames 3 --out "$tmp/a_file/pics" --quiet >/dev/null 2>"$tmp/r.err" || st=$?
[ "$st" -eq 1 ] && grep -q "^texgen: --out $tmp/a_file/pics: Not a directory" "$tmp/r.err" ||
    fail "run --out under a regular file: status $st, want 1 ($(cat "$tmp/r.err"))"
checks=$((checks + 1))
st=0
sh -c 'trap "" XFSZ; ulimit -f 16; exec "$@"' sh "$T" run --out "$tmp/small_pics" --quiet \
    --no-isa-table >/dev/null 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 1 ] || ! grep -q "^texgen run: .*\.png: " "$tmp/r.err"; then
    fail "run, PNG write fails halfway: status $st, want 1 ($(cat "$tmp/r.err"))"
elif [ -n "$(ls -A "$tmp/small_pics" 2>/dev/null)" ]; then
    fail "run, PNG write fails halfway: left $(ls -A "$tmp/small_pics")"
fi

# --------------------------------------------------------------------------------------------
# Output files (one writer for eval --output, pictures and reports: src/scene/outfile.c): a
# regular file is staged beside its final target and renamed onto it, keeping its mode; a
# symbolic link is followed (the link stays, its target gets the data); a FIFO, a device or a
# /dev/fd name is written directly, never replaced.

V1='0 0 0 0.6 0.8 0' # --tci normal: "0.600000024 0.800000012 0 1"
V1_OUT='0.600000024 0.800000012 0 0'
mkdir "$tmp/o"
# out_is NAME FILE: FILE holds exactly V1's output line.
out_is() {
    checks=$((checks + 1))
    [ "$(cat "$2" 2>/dev/null)" = "$V1_OUT" ] || fail "$1: '$(cat "$2" 2>&1)', want '$V1_OUT'"
}
# no_temp NAME DIR: no temporary file (*.tmp.*) left in DIR.
no_temp() {
    checks=$((checks + 1))
    ! ls -A "$2" | grep -q '\.tmp\.' || fail "$1: temporary file left: $(ls -A "$2" | tr '\n' ' ')"
}

echo old >"$tmp/o/private"
chmod 600 "$tmp/o/private"
printf '%s\n' "$V1" | (umask 022 && "$T" eval --tci normal --output "$tmp/o/private") ||
    fail "eval --output over a 0600 file failed"
out_is "eval --output over a 0600 file" "$tmp/o/private"
checks=$((checks + 1))
[ "$(stat -c %a "$tmp/o/private")" = 600 ] ||
    fail "eval --output over a 0600 file: mode is now $(stat -c %a "$tmp/o/private")"
# A new file gets 0666 & ~umask.
printf '%s\n' "$V1" | (umask 027 && "$T" eval --tci normal --output "$tmp/o/new027") ||
    fail "eval --output to a new file failed"
checks=$((checks + 1))
[ "$(stat -c %a "$tmp/o/new027")" = 640 ] ||
    fail "eval --output, umask 027: new file has mode $(stat -c %a "$tmp/o/new027"), want 640"

echo old >"$tmp/o/target"
ln -s target "$tmp/o/link"
printf '%s\n' "$V1" | "$T" eval --tci normal --output "$tmp/o/link" || fail "eval --output to a symlink failed"
checks=$((checks + 1))
[ -L "$tmp/o/link" ] || fail "eval --output to a symlink: the link was replaced"
out_is "eval --output to a symlink: its target" "$tmp/o/target"
# A link whose target does not exist yet (relative, into another directory) creates the target.
mkdir "$tmp/o/sub"
ln -s sub/created "$tmp/o/dangling"
printf '%s\n' "$V1" | "$T" eval --tci normal --output "$tmp/o/dangling" ||
    fail "eval --output to a dangling symlink failed"
checks=$((checks + 1))
[ -L "$tmp/o/dangling" ] || fail "eval --output to a dangling symlink: the link was replaced"
out_is "eval --output to a dangling symlink: the new target" "$tmp/o/sub/created"
no_temp "eval --output to symlinks" "$tmp/o"
no_temp "eval --output to a dangling symlink" "$tmp/o/sub"

mkfifo "$tmp/o/fifo"
timeout 20 cat "$tmp/o/fifo" >"$tmp/o/fifo.read" &
reader=$!
printf '%s\n' "$V1" | timeout 20 "$T" eval --tci normal --output "$tmp/o/fifo" ||
    fail "eval --output to a FIFO failed"
wait "$reader" || fail "eval --output to a FIFO: the reader got no end of file"
checks=$((checks + 1))
[ -p "$tmp/o/fifo" ] || fail "eval --output to a FIFO: the FIFO was replaced"
out_is "eval --output to a FIFO: what the reader read" "$tmp/o/fifo.read"
no_temp "eval --output to a FIFO" "$tmp/o"

# /dev/fd/1 is the process's stdout: appended to at its offset, nothing replaced. (/dev/stdout
# too, but only checked when not root: a regression that renamed onto it would replace the
# system's /dev/stdout.)
echo first >"$tmp/o/stdout.txt"
printf '%s\n' "$V1" | "$T" eval --tci normal --output /dev/fd/1 >>"$tmp/o/stdout.txt" ||
    fail "eval --output /dev/fd/1 failed"
checks=$((checks + 1))
[ "$(cat "$tmp/o/stdout.txt")" = "first
$V1_OUT" ] || fail "eval --output /dev/fd/1 >> file: '$(cat "$tmp/o/stdout.txt")'"
if [ "$(id -u)" -ne 0 ]; then
    printf '%s\n' "$V1" | "$T" eval --tci normal --output /dev/stdout >"$tmp/o/devstdout.txt" ||
        fail "eval --output /dev/stdout failed"
    out_is "eval --output /dev/stdout" "$tmp/o/devstdout.txt"
fi
# A character device (a private /dev/null where this user may make one) stays a device.
if mknod "$tmp/o/null" c 1 3 2>/dev/null; then
    printf '%s\n' "$V1" | "$T" eval --tci normal --output "$tmp/o/null" ||
        fail "eval --output to a character device failed"
    checks=$((checks + 1))
    [ -c "$tmp/o/null" ] || fail "eval --output to a character device: the device node was replaced"
    rm -f "$tmp/o/null"
else
    echo "SKIP eval --output to a character device (mknod not permitted)"
fi
expect_exit "eval --output to a directory" 1 "^texgen: $tmp/o/sub: Is a directory$" \
    "$T" eval --tci normal --input "$tmp/in.txt" --output "$tmp/o/sub"

# Pictures go through the same writer: a picture path that is a symbolic link keeps the link.
mkdir "$tmp/o/pics"
echo old >"$tmp/o/pic_target"
ln -s ../pic_target "$tmp/o/pics/sdk_vs_fixed.png"
checks=$((checks + 1))
st=0
"$T" run --out "$tmp/o/pics" --quiet --no-isa-table >/dev/null 2>"$tmp/r.err" || st=$?
if [ "$st" -ne 0 ]; then
    fail "run with a symlinked picture: status $st ($(cat "$tmp/r.err"))"
elif [ ! -L "$tmp/o/pics/sdk_vs_fixed.png" ]; then
    fail "run with a symlinked picture: the link was replaced"
elif ! head -c 8 "$tmp/o/pic_target" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a"; then
    fail "run with a symlinked picture: the link's target is not the PNG"
fi
no_temp "run with a symlinked picture" "$tmp/o/pics"

# --------------------------------------------------------------------------------------------
# Signals: SIGINT, SIGTERM, SIGHUP and SIGXFSZ (a plain ulimit -f) while eval --output waits
# for input or run writes leave no temporary file (the handler removes it and re-raises: the
# exit status is 128 + the signal's number), and a run that fails or is killed removes the
# --out folder it created (never one that existed before).

mkdir "$tmp/s"
mkfifo "$tmp/s/in"
# signum NAME: the signal's number on Linux (dash's kill -l does not map names to numbers)
signum() {
    case $1 in
    HUP) echo 1 ;;
    INT) echo 2 ;;
    TERM) echo 15 ;;
    XFSZ) echo 25 ;;
    esac
}
# Background jobs of a non-interactive shell start with SIGINT ignored, and under nohup SIGHUP
# is ignored from the start (texgen keeps a signal ignored that was ignored when it started,
# as nohup expects); env resets both where it can (coreutils >= 8.31), else the SIGINT case is
# skipped, and the SIGHUP case too when SIGHUP is ignored here.
if env --default-signal=INT true 2>/dev/null; then
    sigs="TERM INT HUP"
    dflt="env --default-signal=INT,HUP"
else
    sigs="TERM"
    dflt=""
    echo "SKIP eval interrupted by SIGINT and SIGHUP (env --default-signal not available)"
fi
for sig in $sigs; do
    checks=$((checks + 1))
    # shellcheck disable=SC2086 # $dflt is a command prefix or nothing
    $dflt "$T" eval --input "$tmp/s/in" --output "$tmp/s/out.txt" 2>/dev/null &
    pid=$!
    exec 3>"$tmp/s/in"
    printf '0 0 0 0 0 1\n' >&3
    # wait until the staged file exists (eval creates it, out.txt.tmp.XXXXXX, before it reads
    # the first line; any name beside out.txt counts, so that a differently named one fails below)
    n=0
    while ! ls -A "$tmp/s" | grep -q '^out\.txt\.' && [ "$n" -lt 100 ]; do
        sleep 0.1
        n=$((n + 1))
    done
    kill -s "$sig" "$pid"
    st=0
    wait "$pid" || st=$?
    exec 3>&-
    want=$((128 + $(signum "$sig")))
    if [ "$n" -ge 100 ]; then
        fail "eval --output, SIG$sig: the staged file never appeared"
    elif [ "$st" -ne "$want" ]; then
        fail "eval --output, SIG$sig: exit status $st, want $want"
    elif [ "$(ls -A "$tmp/s")" != in ]; then
        fail "eval --output, SIG$sig: left $(ls -A "$tmp/s" | tr '\n' ' ')"
    fi
done
# SIGXFSZ not ignored: the staged file grows past ulimit -f; the process ends by SIGXFSZ
# (153 = 128 + 25), and neither the output nor the temporary file remains.
checks=$((checks + 1))
st=0
sh -c 'ulimit -f 64; exec "$@"' sh "$T" eval --input "$tmp/many.txt" --output "$tmp/s/big.txt" \
    2>/dev/null || st=$?
if [ "$st" -ne $((128 + $(signum XFSZ))) ]; then
    fail "eval --output under ulimit -f, SIGXFSZ: exit status $st"
elif [ "$(ls -A "$tmp/s")" != in ]; then
    fail "eval --output under ulimit -f, SIGXFSZ: left $(ls -A "$tmp/s" | tr '\n' ' ')"
fi
# run: the PNG grows past ulimit -f; its temporary file and the folders run created go.
checks=$((checks + 1))
st=0
sh -c 'ulimit -f 16; exec "$@"' sh "$T" run --out "$tmp/s/made/pics" --quiet --no-isa-table \
    >/dev/null 2>&1 || st=$?
if [ "$st" -ne $((128 + $(signum XFSZ))) ]; then
    fail "run under ulimit -f, SIGXFSZ: exit status $st"
elif [ -e "$tmp/s/made" ]; then
    fail "run under ulimit -f, SIGXFSZ: left $(find "$tmp/s/made" | tr '\n' ' ')"
fi
# ... and with a folder that existed before: the folder stays, empty.
mkdir "$tmp/s/mine"
checks=$((checks + 1))
st=0
sh -c 'ulimit -f 16; exec "$@"' sh "$T" run --out "$tmp/s/mine" --quiet --no-isa-table \
    >/dev/null 2>&1 || st=$?
if [ "$st" -ne $((128 + $(signum XFSZ))) ]; then
    fail "run under ulimit -f into an existing folder: exit status $st"
elif [ ! -d "$tmp/s/mine" ] || [ -n "$(ls -A "$tmp/s/mine")" ]; then
    fail "run under ulimit -f into an existing folder: folder gone or not empty"
fi
# A failed run (the PNG write fails with EFBIG: SIGXFSZ ignored) removes the folder it created.
checks=$((checks + 1))
st=0
sh -c 'trap "" XFSZ; ulimit -f 16; exec "$@"' sh "$T" run --out "$tmp/s/made2/pics" --quiet \
    --no-isa-table >/dev/null 2>&1 || st=$?
{ [ "$st" -eq 1 ] && [ ! -e "$tmp/s/made2" ]; } ||
    fail "failed run: status $st, left $(find "$tmp/s/made2" 2>/dev/null | tr '\n' ' ')"
# SIGTERM while run is blocked writing its plan to a full pipe (256 objects print more than a
# pipe holds): the folder it made before printing goes.
{
    echo 'name = "many"; camera = { frames = 2; orbit = { target = [0.0, 0.0, 0.0]; radius = 3.0; }; };'
    echo 'meshes = ( { name = "s"; kind = "sphere"; radius = 1.0; segments = 8; rings = 4; } );'
    echo 'objects = ('
    i=0
    while [ "$i" -lt 256 ]; do
        [ "$i" -eq 0 ] || echo ','
        echo "{ name = \"o$i\"; mesh = \"s\"; api = \"d3d\"; d3d = { tci = \"cameraspacereflectionvector\"; }; }"
        i=$((i + 1))
    done
    echo ');'
} >"$tmp/s/many.scene"
mkfifo "$tmp/s/pipe"
exec 4<>"$tmp/s/pipe" # a reader that never reads: the pipe fills and run blocks
checks=$((checks + 1))
"$T" run "$tmp/s/many.scene" --out "$tmp/s/made3/pics" --quiet --no-isa-table >"$tmp/s/pipe" \
    2>/dev/null &
pid=$!
n=0
while [ ! -d "$tmp/s/made3/pics" ] && [ "$n" -lt 100 ]; do
    sleep 0.1
    n=$((n + 1))
done
sleep 0.5 # now blocked in write
kill -s TERM "$pid"
st=0
wait "$pid" || st=$?
exec 4<&-
if [ "$st" -ne $((128 + $(signum TERM))) ]; then
    fail "run blocked on stdout, SIGTERM: exit status $st"
elif [ -e "$tmp/s/made3" ]; then
    fail "run blocked on stdout, SIGTERM: left $(find "$tmp/s/made3" | tr '\n' ' ')"
fi

# --------------------------------------------------------------------------------------------
# Write errors on standard output: every command checks stdout when it ends (exit status 1, one
# line on stderr).
for args in "info" "info --json" "--help" "help run" "--version" "plan" "plan --json" "eval --help" \
    "demo --help" "run --frames 3 --no-pictures --no-isa-table --quiet" \
    "run --json --frames 3 --no-pictures --no-isa-table" "eval --tci normal --input $tmp/in.txt"; do
    checks=$((checks + 1))
    st=0
    # shellcheck disable=SC2086 # $args is a list of arguments
    "$T" $args >/dev/full 2>"$tmp/err" || st=$?
    if [ "$st" -ne 1 ]; then
        fail "texgen $args > /dev/full: exit status $st, want 1"
    elif [ "$(wc -l <"$tmp/err")" -ne 1 ] || ! grep -q '^texgen: write error on standard output' "$tmp/err"; then
        fail "texgen $args > /dev/full: stderr '$(cat "$tmp/err")'"
    fi
done
# A closed stdout is an error where the command writes to it, not where it does not.
checks=$((checks + 1))
st=0
"$T" info >&- 2>"$tmp/err" || st=$?
[ "$st" -eq 1 ] && grep -q '^texgen: write error on standard output: Bad file descriptor$' "$tmp/err" ||
    fail "texgen info >&-: status $st, stderr '$(cat "$tmp/err")'"
checks=$((checks + 1))
st=0
printf '%s\n' "$V1" | "$T" eval --tci normal --output "$tmp/o/closed_stdout" >&- 2>"$tmp/err" || st=$?
[ "$st" -eq 0 ] && [ ! -s "$tmp/err" ] ||
    fail "eval --output with stdout closed: status $st, stderr '$(cat "$tmp/err")'"
out_is "eval --output with stdout closed" "$tmp/o/closed_stdout"

# --------------------------------------------------------------------------------------------
# The SDK mappings write (tu, tv, 0, 1), as eval --help says: input texcoords (0.3, 0.4, 0.7, 0.9)
# do not show through. n = (0.6, 0.8, 0), identity WV: tu = 0.5(1 + 0.6) = 0.8, tv = 0.5(1 - 0.8)
# = 0.1. (The legacy loop's skipped vertices print their input texcoords: checked above.)
for tci in sdk-spheremap legacy-sdk-spheremap; do
    eval_is "d3d $tci writes (tu, tv, 0, 1)" "0.8 0.1 0 1" "0 0 0 0.6 0.8 0 0.3 0.4 0.7 0.9" \
        --tci "$tci" --tex-count 4
done
checks=$((checks + 1))
"$T" eval --help >"$tmp/help"
grep -q 'write (tu, tv, 0, 1)' "$tmp/help" || fail "eval --help does not say the SDK mappings write (tu, tv, 0, 1)"
! grep -q 's, t only' "$tmp/help" || fail "eval --help still says the SDK mappings write s, t only"

# --------------------------------------------------------------------------------------------
# Numbers: underflow is an error like overflow; subnormal values that round to a nonzero float
# are that float; exact zeros are zeros. 1e-40 rounds to 71362 * 2^-149 = 9.9999461e-41 (%.9g),
# 0x1.8p-150 to 2^-149 = 1.40129846e-45; 0x1p-150 is a tie between 0 and 2^-149 and rounds to
# even, 0. (Compared as text: the numeric tolerance of eval_is would take 0 for them. The
# position transform's sums turn -0 into +0.)
eval_fails "underflow to 0" '0 0 1e-46 0 0 1\n' \
    "^texgen: <stdin>:1: '1e-46' is too small for a float \(underflows to 0\) \(number 3\)$" --tci position
eval_fails "negative underflow to 0" '0 -1e-50 0 0 0 1\n' "'-1e-50' is too small for a float" --tci position
eval_fails "hex underflow to 0 (tie to even)" '0 0 0x1p-150 0 0 1\n' "'0x1p-150' is too small" --tci position
eval_fails "underflow in an option" '' "^texgen eval: --world: '1e-50' is too small for a float \(underflows to 0\)$" \
    --world 1e-50,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1
eval_fails "overflow" '0 0 0 0 0 1e39\n' "'1e39' is out of float range \(overflows to infinity\)" --tci normal
checks=$((checks + 1))
printf '0 0 1e-40 0 0 1\n0x1.8p-150 -0 0e5 0 0 1\n0.000e-99999 0x0p-9999 -0.0 0 0 1\n' |
    "$T" eval --tci position >"$tmp/got" 2>"$tmp/err" || fail "subnormals and zeros: $(cat "$tmp/err")"
[ "$(cat "$tmp/got")" = "0 0 9.9999461e-41 0
1.40129846e-45 0 0 0
0 0 0 0" ] || fail "subnormals and zeros: got '$(tr '\n' '|' <"$tmp/got")'"

# --------------------------------------------------------------------------------------------
# TEXGEN_ISA: any case is the ISA (the library's cap); an unknown value is ignored with one
# warning on stderr.
checks=$((checks + 1))
st=0
TEXGEN_ISA=SSE2 "$T" info >"$tmp/info.up" 2>"$tmp/err" || st=$?
{ [ "$st" -eq 0 ] && [ ! -s "$tmp/err" ] && grep -Eq '^ISA cap: +sse2 \(tg_isa_cap = 1\)' "$tmp/info.up" &&
    grep -q '^  TEXGEN_ISA=SSE2$' "$tmp/info.up"; } ||
    fail "TEXGEN_ISA=SSE2: status $st, stderr '$(cat "$tmp/err")', $(grep -A1 '^ISA cap' "$tmp/info.up" | tr '\n' ' ')"
checks=$((checks + 1))
TEXGEN_ISA=Scalar "$T" info 2>"$tmp/err" | grep -Eq '^ISA in use: scalar ' || fail "TEXGEN_ISA=Scalar is not in use"
[ ! -s "$tmp/err" ] || fail "TEXGEN_ISA=Scalar: stderr '$(cat "$tmp/err")'"
for cmd in info --version "eval --tci normal --input $tmp/in.txt"; do
    checks=$((checks + 1))
    st=0
    # shellcheck disable=SC2086
    TEXGEN_ISA=foo "$T" $cmd >"$tmp/got" 2>"$tmp/err" || st=$?
    [ "$st" -eq 0 ] && [ "$(cat "$tmp/err")" = \
        "texgen: warning: TEXGEN_ISA='foo' is not an ISA name (scalar, sse2, avx2, avx512); ignored" ] ||
        fail "TEXGEN_ISA=foo texgen $cmd: status $st, stderr '$(cat "$tmp/err")'"
done
checks=$((checks + 1))
TEXGEN_ISA=foo "$T" info 2>/dev/null | grep -Eq '^ISA cap: +avx512 .*no cap' ||
    fail "TEXGEN_ISA=foo: a cap was applied"

echo "test_cli: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
