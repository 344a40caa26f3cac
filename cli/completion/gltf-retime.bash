# bash completion for gltf-retime: subcommands, their options, and glTF files or folders as arguments.
_gltf_retime() {
  local cur prev sub
  cur=${COMP_WORDS[COMP_CWORD]}
  prev=${COMP_WORDS[COMP_CWORD-1]}
  sub=${COMP_WORDS[1]}
  local subs="resample convert inspect tracks plot preview help"
  if ((COMP_CWORD == 1)); then
    COMPREPLY=($(compgen -W "$subs --help --version" -- "$cur"))
    return
  fi
  local common="-o --output --in-place -j --jobs --keep-going -q --quiet --format --report --repair --max-keys
    --max-memory --max-work --no-measure --shard --manifest --skip-unchanged --embed-resources --allow-root --max-resource-bytes --report-html --report-as --preview --help"
  local opts
  case $sub in
    resample) opts="$common --fps --speed --duration --trim --keep-trim-times --animation --max-error --max-vertex-error
      --reduce --rotation-tolerance --translation-tolerance --scale-tolerance --weights-tolerance --vertex-tolerance
      --drop-rest-channels --quantize-rotations --compress" ;;
    convert) opts="$common --reduce --rotation-tolerance --translation-tolerance --scale-tolerance --weights-tolerance
      --vertex-tolerance --drop-rest-channels --quantize-rotations --compress" ;;
    inspect) opts="--channels --json --euler --gimbal-threshold --allow-root --max-resource-bytes --help" ;;
    tracks) opts="export import -o --animation --node --path --as --degrees --radians --format --at --gimbal-threshold --from --replace
      --max-memory --allow-root --max-resource-bytes --help" ;;
    plot) opts="-o --compare --animation --node --as --max-panels --allow-root --max-resource-bytes --help" ;;
    preview) opts="-o --compare --allow-root --max-resource-bytes --help" ;;
    help) COMPREPLY=($(compgen -W "$subs" -- "$cur")); return ;;
  esac
  case $prev in
    --format) COMPREPLY=($(compgen -W "gltf glb csv json" -- "$cur")); return ;;
    --path) COMPREPLY=($(compgen -W "rotation translation scale all" -- "$cur")); return ;;
    --as) COMPREPLY=($(compgen -W "quat euler:XYZ euler:XZY euler:YXZ euler:YZX euler:ZXY euler:ZYX axis-angle matrix" -- "$cur")); return ;;
    --report-as) COMPREPLY=($(compgen -W "angle euler:XYZ euler:XZY euler:YXZ euler:YZX euler:ZXY euler:ZYX" -- "$cur")); return ;;
    --euler) COMPREPLY=($(compgen -W "XYZ XZY YXZ YZX ZXY ZYX" -- "$cur")); return ;;
    --quantize-rotations) COMPREPLY=($(compgen -W "16 8" -- "$cur")); return ;;
    --compress) COMPREPLY=($(compgen -W "none meshopt" -- "$cur")); return ;;
    --allow-root) compopt -o dirnames 2>/dev/null; COMPREPLY=($(compgen -d -- "$cur")); return ;;
    --fps|--speed|--duration|--trim|--max-error|--max-vertex-error|-j|--jobs|--max-keys|--max-memory|--max-work|--shard|--animation|--node|--max-panels|--max-resource-bytes) return ;;
  esac
  if [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W "$opts" -- "$cur"))
  else
    compopt -o filenames 2>/dev/null
    COMPREPLY=($(compgen -f -X '!*.@(gltf|glb|GLTF|GLB|csv|json|svg|html)' -- "$cur") $(compgen -d -- "$cur"))
  fi
}
complete -F _gltf_retime gltf-retime
