#!/usr/bin/env bash
# A throw-away OpenSSH sshd on 127.0.0.1 for the deployment tests (CTest fixture).
#   sshd_fixture.sh start DIR   generates host and client keys, picks a free port, starts sshd
#   sshd_fixture.sh stop DIR    stops it (by the pid in DIR/sshd.pid)
# DIR then holds: port, user, client_key (authorised), stranger_key (not authorised),
# known_hosts (the right host key), wrong_known_hosts (another key for the same host:port),
# host_key.fingerprint, robot/ (a folder to deploy into) and sshd.log.
set -euo pipefail
action=${1:?start|stop}
dir=${2:?fixture folder}
sshd=/usr/sbin/sshd

stop() {
    if [ -f "$dir/sshd.pid" ]; then
        pid=$(cat "$dir/sshd.pid")
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        rm -f "$dir/sshd.pid"
    fi
}

if [ "$action" = stop ]; then
    stop
    exit 0
fi
[ "$action" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ -x "$sshd" ] || { echo "sshd_fixture: $sshd missing (apt-get install openssh-server)" >&2; exit 1; }

stop
rm -rf "$dir"
mkdir -p "$dir/robot"
dir=$(cd "$dir" && pwd)
[ "$(id -u)" -ne 0 ] || mkdir -p /run/sshd # a root sshd refuses to start without it
ssh-keygen -q -t ed25519 -N '' -C hm-test-host -f "$dir/host_key"
ssh-keygen -q -t ed25519 -N '' -C hm-test-other-host -f "$dir/other_host_key"
ssh-keygen -q -t ed25519 -N '' -C hm-test-client -f "$dir/client_key"
ssh-keygen -q -t ed25519 -N '' -C hm-test-stranger -f "$dir/stranger_key"
cp "$dir/client_key.pub" "$dir/authorized_keys"
chmod 600 "$dir"/*_key "$dir/authorized_keys"
id -un > "$dir/user"
ssh-keygen -l -E sha256 -f "$dir/host_key.pub" | awk '{print $2}' > "$dir/host_key.fingerprint"

# A free port: try random high ports until sshd binds one (it exits non-zero when it cannot).
for attempt in $(seq 30); do
    port=$(( 20000 + (RANDOM * 32768 + RANDOM) % 40000 ))
    cat > "$dir/sshd_config" <<CONF
Port $port
ListenAddress 127.0.0.1
HostKey $dir/host_key
PidFile $dir/sshd.pid
AuthorizedKeysFile $dir/authorized_keys
UsePAM no
StrictModes no
PubkeyAuthentication yes
PasswordAuthentication no
KbdInteractiveAuthentication no
PermitRootLogin prohibit-password
AllowTcpForwarding yes
AllowAgentForwarding no
X11Forwarding no
Subsystem sftp internal-sftp
LogLevel VERBOSE
CONF
    if "$sshd" -f "$dir/sshd_config" -E "$dir/sshd.log"; then
        for _ in $(seq 50); do [ -s "$dir/sshd.pid" ] && break; sleep 0.1; done
        echo "$port" > "$dir/port"
        echo "[127.0.0.1]:$port $(cut -d' ' -f1,2 "$dir/host_key.pub")" > "$dir/known_hosts"
        echo "[127.0.0.1]:$port $(cut -d' ' -f1,2 "$dir/other_host_key.pub")" > "$dir/wrong_known_hosts"
        echo "sshd_fixture: sshd on 127.0.0.1:$port (pid $(cat "$dir/sshd.pid")), folder $dir"
        exit 0
    fi
done
echo "sshd_fixture: sshd did not start; its log:" >&2
cat "$dir/sshd.log" >&2 || true
exit 1
