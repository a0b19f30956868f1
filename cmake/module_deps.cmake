# The module dependency rules: which module under src/ (and kernels/) may
# include and link which. One table, read by the architecture test
# (tests/architecture/check_module_deps.cmake) and described in
# docs/architecture.md. The order is the data flow: a module may only use
# modules listed before it, so there is no cycle.
set(PFW_MODULES common kernels signal core rig wheel ident diagnose compare io run sweep extend cli)
set(PFW_DEPS_common "")
set(PFW_DEPS_kernels "")
set(PFW_DEPS_signal common)
set(PFW_DEPS_core common kernels)
set(PFW_DEPS_rig common kernels)
set(PFW_DEPS_wheel common kernels signal core rig)
set(PFW_DEPS_ident common signal)
set(PFW_DEPS_diagnose common signal ident)
set(PFW_DEPS_compare common signal ident diagnose)
set(PFW_DEPS_io common kernels signal core rig wheel ident)
set(PFW_DEPS_run common kernels signal core rig wheel ident io)
set(PFW_DEPS_sweep common io run)
set(PFW_DEPS_extend common kernels signal core rig wheel ident diagnose compare io sweep)
set(PFW_DEPS_cli common kernels signal core rig wheel ident diagnose compare io run sweep extend)
