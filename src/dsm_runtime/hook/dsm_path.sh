# puts the dsm command (lib/dsm_runtime/dsm) on PATH when the workspace is sourced
_colcon_prepend_unique_value PATH "$COLCON_CURRENT_PREFIX/lib/dsm_runtime"
