# bash completion for pdwcam. Installed by `cmake --install` into
# share/bash-completion/completions/pdwcam. The commands and each command's options are read
# from `pdwcam --help` / `pdwcam COMMAND --help`, so they follow the installed binary.

_pdwcam() {
    local cur prev cmd i
    cur=${COMP_WORDS[COMP_CWORD]}
    prev=${COMP_WORDS[COMP_CWORD-1]}
    local commands="compile show simulate preview presets lint batch batch-merge schema inverse report help"
    cmd=""
    for ((i = 1; i < COMP_CWORD; i++)); do
        case " $commands " in
        *" ${COMP_WORDS[i]} "*) cmd=${COMP_WORDS[i]}; break ;;
        esac
    done
    case "$prev" in
    --printer | --material | --process)
        # Embedded presets by name, or preset files (.json, PrusaSlicer .ini).
        local kind=${prev#--}
        local names
        names=$(pdwcam presets 2>/dev/null | awk -v k="$kind" '$1 == k { print $2 }')
        COMPREPLY=($(compgen -W "$names" -- "$cur") $(compgen -f -X '!*.@(json|ini)' -- "$cur"))
        return 0
        ;;
    --model) COMPREPLY=($(compgen -W "auto planar 3d" -- "$cur")); return 0 ;;
    --slider-bumps) COMPREPLY=($(compgen -W "slide catch" -- "$cur")); return 0 ;;
    --linear-solver) COMPREPLY=($(compgen -W "cholmod cholmod-supernodal eigen-ldlt cg" -- "$cur")); return 0 ;;
    --order) COMPREPLY=($(compgen -W "sequential together" -- "$cur")); return 0 ;;
    -o | --output | --json | --svg | --vtp | --pvd | --gcode | --report)
        COMPREPLY=($(compgen -f -- "$cur")); return 0 ;;
    esac
    if [[ $cmd == help ]]; then
        COMPREPLY=($(compgen -W "$commands" -- "$cur"))
        return 0
    fi
    if [[ $cur == -* ]]; then
        local opts
        opts=$(pdwcam ${cmd:+"$cmd"} --help 2>/dev/null | grep -oE -- '(^|[ ,])--?[A-Za-z][A-Za-z0-9-]*' |
            tr -d ' ,' | sort -u)
        COMPREPLY=($(compgen -W "$opts" -- "$cur"))
        return 0
    fi
    case "$cmd" in
    schema)
        COMPREPLY=($(compgen -W "design preset sweep inverse-target output lint preview simulation crossings batch-manifest" -- "$cur"))
        return 0
        ;;
    lint) COMPREPLY=($(compgen -f -X '!*.@(gcode|gco|g)' -- "$cur")) ;;
    presets) COMPREPLY=() ;;
    batch-merge) COMPREPLY=($(compgen -f -X '!*.json' -- "$cur")) ;;
    "") COMPREPLY=($(compgen -W "$commands" -- "$cur") $(compgen -f -X '!*.json' -- "$cur")) ;;
    *) COMPREPLY=($(compgen -f -X '!*.json' -- "$cur")) ;;
    esac
    # Directories, to walk into.
    COMPREPLY+=($(compgen -d -S / -- "$cur"))
}
shopt -s extglob 2>/dev/null
complete -o nospace -o filenames -F _pdwcam pdwcam
