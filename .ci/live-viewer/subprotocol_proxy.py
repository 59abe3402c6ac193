"""A TCP proxy for a Foxglove WebSocket server that speaks only `foxglove.sdk.v1`
(the foxglove SDK >= 0.2x) to a client that asks for `foxglove.websocket.v1`
(Foxglove Studio <= 1.x): the opening handshake's Sec-WebSocket-Protocol is
rewritten each way; every byte after it is passed through unchanged.

usage: subprotocol_proxy.py LISTEN_PORT_FILE UPSTREAM_PORT"""
import socket, sys, threading

OLD, NEW = b"foxglove.websocket.v1", b"foxglove.sdk.v1"

def pipe(src, dst):
    try:
        while True:
            data = src.recv(65536)
            if not data:
                break
            dst.sendall(data)
    except OSError:
        pass
    finally:
        for s in (src, dst):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

def head(sock):
    """The bytes up to and including the end of the HTTP head."""
    buf = b""
    while b"\r\n\r\n" not in buf:
        chunk = sock.recv(4096)
        if not chunk:
            break
        buf += chunk
    return buf

def serve(client, upstream_port):
    upstream = socket.create_connection(("127.0.0.1", upstream_port))
    upstream.sendall(head(client).replace(OLD, NEW))
    response = head(upstream)
    client.sendall(response.replace(NEW, OLD))
    threading.Thread(target=pipe, args=(client, upstream), daemon=True).start()
    pipe(upstream, client)

def main():
    port_file, upstream_port = sys.argv[1], int(sys.argv[2])
    listener = socket.socket()
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(("127.0.0.1", 0))
    listener.listen()
    with open(port_file, "w") as f:
        f.write(str(listener.getsockname()[1]))
    while True:
        client, _ = listener.accept()
        threading.Thread(target=serve, args=(client, upstream_port), daemon=True).start()

main()
