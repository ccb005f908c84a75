#!/usr/bin/env bash
# `cmake --install` into a scratch prefix: the binary runs from there, the manual page and the
# shell completions are where distributions look, the completion offers every command and each
# command's options, and the manual names every command.
set -uo pipefail
build=$1
src=$2
fails=0
check() {
    local what=$1
    shift
    if "$@"; then :; else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
check "install: exit 0" test $? -eq 0
check "bin/pdwcam installed" test -x "$prefix/bin/pdwcam"
check "installed binary runs" bash -c "'$prefix/bin/pdwcam' --version | grep -q '^pdwcam '"
man1="$prefix/share/man/man1/pdwcam.1"
check "man page installed" test -f "$man1"
check "man page carries the version" grep -q "pdwcam $("$prefix/bin/pdwcam" --version | cut -d' ' -f2)" "$man1"
bashc="$prefix/share/bash-completion/completions/pdwcam"
check "bash completion installed" test -f "$bashc"
check "zsh completion installed" test -f "$prefix/share/zsh/site-functions/_pdwcam"
check "zsh completion parses" bash -c "command -v zsh >/dev/null || exit 0; zsh -n '$prefix/share/zsh/site-functions/_pdwcam'"

# Every command of `pdwcam --help` is in the man page and the completion.
commands=$("$prefix/bin/pdwcam" --help | awk '/^Subcommands:/ {on = 1; next} on && !NF {exit} on {print $1}')
check "the binary lists its commands" test -n "$commands"
for c in $commands; do
    check "man page names $c" bash -c "sed 's/\\\\-/-/g' '$man1' | grep -qE '^\\.BR? $c( |\$)'"
done

# Ask the bash completion, with the installed binary first on PATH.
complete_words() { # words... (the last is the one being completed)
    PATH="$prefix/bin:$PATH" bash -c '
        source "$0"
        COMP_WORDS=("$@")
        COMP_CWORD=$(($# - 1))
        _pdwcam
        printf "%s\n" "${COMPREPLY[@]}"' "$bashc" "$@"
}
got=$(complete_words pdwcam "")
for c in $commands; do
    check "bash completes the command $c" grep -qx "$c" <<<"$got"
done
for c in $commands; do
    [[ $c == help ]] && continue
    opts=$("$prefix/bin/pdwcam" "$c" --help | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u)
    got=$(complete_words pdwcam "$c" --)
    for o in $opts; do
        check "bash completes $c $o" grep -qx -- "$o" <<<"$got"
    done
done
got=$(complete_words pdwcam lint --printer prusa-m)
check "bash completes --printer with the embedded presets" grep -qx "prusa-mk4s" <<<"$got"
got=$(complete_words pdwcam help pre)
check "bash completes help's command" grep -qx "preview" <<<"$got"

echo "install: $fails failures"
test "$fails" -eq 0
