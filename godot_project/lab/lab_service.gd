## Finds the Motion Lab's Python service, or starts it: `muybridge lab serve --port 0
## --info-file F --save-dir D` (docs/lab-protocol.md). The server writes F ({url, port, token,
## pid}) once it listens; this node polls for it and then emits `found`. The process it started
## is killed when the node leaves the tree (the Lab closes), and it is given `--parent-pid`, so
## no server outlives its window even when the Lab is killed hard.
##   MUYBRIDGE_LAB_URL + MUYBRIDGE_LAB_TOKEN   use a server that is already running
##   MUYBRIDGE_LAB_CMD                         the muybridge executable (else <repo>/.venv/bin/muybridge)
##   MUYBRIDGE_LAB_SAVE_DIR                    where `save` writes (else <repo>/out/lab)
extends Node

signal found(url: String, token: String)
signal failed(message: String)

const MISSING := "Python side not found: run `make setup` (or set MUYBRIDGE_LAB_CMD to the muybridge executable)"
const OUTPUT_KEPT := 4000  # characters of the server's output kept for error messages

## where the server writes its address; a second Lab finds a running server there
var info_path := "user://lab/server.json"
var save_dir := ""
## how long the server may take to listen (Python and MuJoCo imports, the model build)
var startup_timeout_s := 20.0
## more arguments for `muybridge lab serve` (--gait-file, --froude ...); a path relative to
## the repository root is made absolute (Godot runs in godot_project/, the server with it)
var server_args := PackedStringArray()
## false: always start a fresh server, whatever runs already (tests: each starts from the
## default state)
var reuse_running := true

var pid := -1  ## the process this node started (-1: none)
var starting := false
var _started_ms := 0
var _stdio: FileAccess = null
var _stderr: FileAccess = null
var _output := ""


## Emits `found` (now or when the started server listens) or `failed`.
func start() -> void:
	var env_url := OS.get_environment("MUYBRIDGE_LAB_URL")
	if reuse_running and env_url != "":
		found.emit.call_deferred(env_url, OS.get_environment("MUYBRIDGE_LAB_TOKEN"))
		return
	if reuse_running:
		var info := read_info()
		if not info.is_empty() and process_alive(int(info.pid)):
			found.emit.call_deferred(str(info.url), str(info.token))
			return
	start_own()


## Starts a new server (after a running one refused us, too).
func start_own() -> void:
	stop()
	var exe := executable()
	if exe == "" or not FileAccess.file_exists(exe):
		failed.emit.call_deferred(MISSING + ("" if exe == "" else " (looked for %s)" % exe))
		return
	var info_file := ProjectSettings.globalize_path(info_path)
	DirAccess.make_dir_recursive_absolute(info_file.get_base_dir())
	if FileAccess.file_exists(info_file):
		DirAccess.remove_absolute(info_file)  # a stale address must not be taken for the new one
	var dir := save_dir if save_dir != "" else default_save_dir()
	DirAccess.make_dir_recursive_absolute(dir)
	# --parent-pid: the server stops by itself when this process ends, even when it is killed
	# too hard for _exit_tree to run
	var args := PackedStringArray(["lab", "serve", "--port", "0", "--info-file", info_file,
		"--save-dir", dir, "--parent-pid", str(OS.get_process_id())])
	for a in server_args:
		var in_repo := repo_root().path_join(a)
		args.append(in_repo if a.is_relative_path() and FileAccess.file_exists(in_repo) else a)
	# pipes, not create_process: the server's own error message is the best one to show when
	# it fails to start; they are drained every frame so that a chatty server never blocks
	var proc := OS.execute_with_pipe(exe, args, false)
	if proc.is_empty():
		failed.emit.call_deferred("cannot start %s %s" % [exe, " ".join(args)])
		return
	pid = int(proc.pid)
	_stdio = proc.stdio
	_stderr = proc.stderr
	_output = ""
	starting = true
	_started_ms = Time.get_ticks_msec()


## Whether a process that is not ours runs: OS.is_process_running waits on the pid, which for
## a process this one did not start logs an error (ECHILD); `kill -0` only asks.
static func process_alive(process_id: int) -> bool:
	if process_id <= 0:
		return false
	if OS.get_name() in ["Linux", "macOS", "FreeBSD", "NetBSD", "OpenBSD", "BSD"]:
		return OS.execute("kill", ["-0", str(process_id)]) == 0
	return OS.is_process_running(process_id)


## The muybridge executable: $MUYBRIDGE_LAB_CMD, else the repository's virtual environment.
static func executable() -> String:
	var env := OS.get_environment("MUYBRIDGE_LAB_CMD")
	if env != "":
		return env
	return repo_root().path_join(".venv/bin/muybridge")


## The repository around godot_project/ (res:// globalised, one level up).
static func repo_root() -> String:
	return ProjectSettings.globalize_path("res://").trim_suffix("/").get_base_dir()


## $MUYBRIDGE_LAB_SAVE_DIR, else out/lab/ of the repository (next to the other run outputs,
## where `muybridge simulate` is run from), else user://lab/saves.
static func default_save_dir() -> String:
	var env := OS.get_environment("MUYBRIDGE_LAB_SAVE_DIR")
	if env != "":
		return env
	if FileAccess.file_exists(repo_root().path_join("pyproject.toml")):
		return repo_root().path_join("out/lab")
	return ProjectSettings.globalize_path("user://lab/saves")


## The info file's {url, port, token, pid}, or {} while it is missing or incomplete.
func read_info() -> Dictionary:
	var path := ProjectSettings.globalize_path(info_path)
	if not FileAccess.file_exists(path):
		return {}
	var data: Variant = JSON.parse_string(FileAccess.get_file_as_string(path))
	if not data is Dictionary or not data.get("url") is String or not data.has("token") or not data.has("pid"):
		return {}  # not written completely yet
	return data


## What the started server printed lately (its error, when it failed).
func output() -> String:
	return _output.strip_edges()


func _process(_delta: float) -> void:
	_drain()
	if not starting:
		return
	var info := read_info()
	if not info.is_empty():
		starting = false
		found.emit(str(info.url), str(info.token))
	elif not OS.is_process_running(pid):
		starting = false
		var code := OS.get_process_exit_code(pid)
		pid = -1
		_drain()
		var tail := output().right(600)
		failed.emit("the lab server exited (code %d) before it listened%s" % [code,
			(":\n" + tail) if tail != "" else ""])
	elif Time.get_ticks_msec() - _started_ms > startup_timeout_s * 1000.0:
		starting = false
		var tail := output().right(600)
		stop()
		failed.emit("the lab server did not listen within %.0f s%s" % [startup_timeout_s,
			(":\n" + tail) if tail != "" else ""])


func _drain() -> void:
	for pipe in [_stdio, _stderr]:
		if pipe == null:
			continue
		var chunk: PackedByteArray = pipe.get_buffer(65536)
		if not chunk.is_empty():
			_output = (_output + chunk.get_string_from_utf8()).right(OUTPUT_KEPT)


## Stops the server this node started (a server found running is left alone): SIGTERM first,
## so that it can stop its score workers and remove its info file, then OS.kill (SIGKILL)
## after a short grace.
func stop() -> void:
	starting = false
	if pid > 0 and OS.is_process_running(pid):
		if OS.get_name() in ["Linux", "macOS", "FreeBSD"]:
			OS.execute("kill", ["-TERM", str(pid)])
			var t0 := Time.get_ticks_msec()
			while OS.is_process_running(pid) and Time.get_ticks_msec() - t0 < 1000:
				OS.delay_msec(20)
		if OS.is_process_running(pid):
			OS.kill(pid)
	pid = -1
	_stdio = null
	_stderr = null


func _exit_tree() -> void:
	stop()


func _notification(what: int) -> void:
	if what == NOTIFICATION_PREDELETE or what == NOTIFICATION_WM_CLOSE_REQUEST:
		stop()
