# The output: SVG (default) or, with -e "png=1", PNG; size W x H; file `out`.
if (exists("png") && png) {
    set terminal pngcairo size W,H font "Helvetica,11"
} else {
    set terminal svg size W,H dynamic font "Helvetica,11"
}
set output out
