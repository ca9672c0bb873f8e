## One WebSocket connection to `muybridge lab serve` (docs/lab-protocol.md): sends `hello` with
## the token as soon as the socket opens, parses and validates every message (lab_protocol.gd)
## and emits one signal per server message type. Outgoing messages are validated too and get
## an increasing `id`, so that acks, errors and frame.applied can be matched to them.
extends Node

const LabProtocol := preload("res://lab/lab_protocol.gd")

signal opened  ## the socket is open and hello is sent
signal closed(reason: String)
signal welcome(msg: Dictionary)
signal state(msg: Dictionary)
signal frame(msg: Dictionary)
signal ack(msg: Dictionary)
signal error(msg: Dictionary)  ## an `error` message from the server
signal score_result(msg: Dictionary)
signal saved(msg: Dictionary)
signal evolve_progress(msg: Dictionary)
signal evolve_done(msg: Dictionary)
signal cma_result(msg: Dictionary)
signal other(msg: Dictionary)  ## a valid server message the Lab has no panel for
## something on this side went wrong: an invalid incoming or outgoing message
signal problem(text: String)

enum Status { IDLE, CONNECTING, OPEN, CLOSED }

var status := Status.IDLE
var authenticated := false  ## after `welcome`
var url := ""
var last_problem := ""
## frames arrive at 60 Hz while a software-rendered window may draw at a few frames per
## second: room for seconds of them between two polls (the default 64 KiB holds ~0.3 s)
var inbound_buffer_bytes := 8 * 1024 * 1024

var _ws: WebSocketPeer = null
var _token := ""
var _next_id := 1


func connect_to(to_url: String, token: String) -> int:
	close()
	url = to_url
	_token = token
	_ws = WebSocketPeer.new()
	_ws.inbound_buffer_size = inbound_buffer_bytes
	_ws.max_queued_packets = 16384
	authenticated = false
	var err := _ws.connect_to_url(url)
	status = Status.CONNECTING if err == OK else Status.CLOSED
	return err


func close() -> void:
	if _ws != null and _ws.get_ready_state() != WebSocketPeer.STATE_CLOSED:
		_ws.close()
	_ws = null
	status = Status.IDLE
	authenticated = false


## Leaving the tree (the Lab closes): the socket goes first, so that a server being stopped
## (lab_service.gd, a sibling that leaves after this node) need not wait for our close
## handshake, which nobody would answer.
func _exit_tree() -> void:
	close()


func is_open() -> bool:
	return status == Status.OPEN


## Sends a client message (from LabProtocol's builders); returns its id, or -1 when the
## message is invalid (the `problem` signal says why) or the socket is not open.
func send(msg: Dictionary) -> int:
	var out := msg.duplicate()
	var id := _next_id
	out.id = id
	var why := LabProtocol.check_client(out)
	if why != "":
		_problem("not sent: " + why)
		return -1
	if _ws == null or _ws.get_ready_state() != WebSocketPeer.STATE_OPEN:
		_problem("not sent (not connected): %s" % out.type)
		return -1
	_next_id += 1
	_ws.send_text(JSON.stringify(out))
	return id


func _process(_delta: float) -> void:
	poll()


## Reads everything that has arrived (also called by tests that wait in a loop).
func poll() -> void:
	if _ws == null:
		return
	_ws.poll()
	var ready_state := _ws.get_ready_state()
	if ready_state == WebSocketPeer.STATE_OPEN and status == Status.CONNECTING:
		status = Status.OPEN
		_ws.send_text(JSON.stringify(LabProtocol.hello(_token)))
		opened.emit()
	while _ws != null and _ws.get_available_packet_count() > 0:
		var packet := _ws.get_packet()
		if _ws.was_string_packet():
			_receive(packet.get_string_from_utf8())
		else:
			_problem("binary frame ignored (the protocol is JSON text)")
	if _ws != null and ready_state == WebSocketPeer.STATE_CLOSED and status != Status.CLOSED:
		status = Status.CLOSED
		authenticated = false
		var code := _ws.get_close_code()
		var reason := _ws.get_close_reason()
		closed.emit("closed (code %d%s)" % [code, (": " + reason) if reason != "" else ""]
			if code >= 0 else "no connection to %s" % url)


func _receive(text: String) -> void:
	var json := JSON.new()
	if json.parse(text) != OK:
		_problem("server sent invalid JSON: %s" % json.get_error_message())
		return
	var msg: Variant = json.data
	var why := LabProtocol.check_server(msg)
	if why != "":
		_problem("server message rejected: " + why)
		return
	match msg.type as String:
		"welcome":
			authenticated = true
			welcome.emit(msg)
		"state": state.emit(msg)
		"frame": frame.emit(msg)
		"ack": ack.emit(msg)
		"error": error.emit(msg)
		"score_result": score_result.emit(msg)
		"saved": saved.emit(msg)
		"evolve_progress": evolve_progress.emit(msg)
		"evolve_done": evolve_done.emit(msg)
		"cma_result": cma_result.emit(msg)
		_: other.emit(msg)


func _problem(text: String) -> void:
	last_problem = text
	problem.emit(text)
