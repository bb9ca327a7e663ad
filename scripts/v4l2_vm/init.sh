#!/bin/busybox sh
# PID 1 of the V4L2 test VM (built into the initramfs by scripts/v4l2_vm/initramfs.py).
# Loads the 9p modules, mounts the host's root (read-only) and the run's work folder (read-write), loads vivid
# with the options of the run, prepares /proc, /sys, /dev and /tmp inside the host root, and runs
# <work>/command.sh there in a chroot. Everything it prints goes to the serial console, which the host reads;
# the last marker line carries the command's exit status. It never returns: the VM powers off.
/bin/busybox --install -s /bin
export PATH=/bin

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

# The host puts a fresh token on the kernel command line, so no output of the command can fake a marker.
TOKEN=none
for word in $(cat /proc/cmdline); do
  case "$word" in v4l2vm.token=*) TOKEN="${word#v4l2vm.token=}" ;; esac
done
marker() { echo "@@v4l2vm:$TOKEN:$1@@"; }
halt_vm() { sync; poweroff -f; sleep 5; echo o > /proc/sysrq-trigger; }
fail() {
  echo "v4l2vm init: $*"
  dmesg | tail -n 25
  marker "setup-failed"
  halt_vm
}

while read -r module; do
  insmod "/$module" || fail "insmod $module failed"
done < /etc/modules.boot

# 9p: msize 512000 is the largest the virtio transport of this kernel takes; `loose` caches the read-only root.
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,cache=loose,ro hostroot /host || fail "mount hostroot"
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 work /job || fail "mount work"
[ -f /job/job.conf ] || fail "no job.conf in the work folder"
. /job/job.conf  # VIVID_OPTS, WORKDIR (host path of /job), TMP_BINDS

while read -r module; do
  case "$module" in
    */vivid.ko) insmod "/$module" $VIVID_OPTS || fail "insmod vivid $VIVID_OPTS failed" ;;
    *) insmod "/$module" || fail "insmod $module failed" ;;
  esac
done < /etc/modules.media
marker "modules-loaded"

# The chroot is the host's own root, read-only; give it fresh kernel filesystems and writable scratch space.
mount -t proc proc /host/proc || fail "mount /host/proc"
mount -t sysfs sysfs /host/sys || fail "mount /host/sys"
mount -t devtmpfs devtmpfs /host/dev || fail "mount /host/dev"
mkdir -p /host/dev/pts /host/dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs -o mode=1777 tmpfs /host/dev/shm
# The guest's /tmp is its own tmpfs. Folders of the run under the host's /tmp (TMP_BINDS: a checkout cloned
# there, its venv) are bound back at the same paths, read-only, from the host root share's view of /tmp.
if [ -n "$TMP_BINDS" ]; then
  mkdir -p /hosttmp
  mount -o bind /host/tmp /hosttmp || fail "bind the host's /tmp"
fi
mount -t tmpfs -o mode=1777 tmpfs /host/tmp || fail "mount /host/tmp"
for path in $TMP_BINDS; do
  mkdir -p "/host$path" || fail "mkdir $path"
  mount -o bind "/hosttmp${path#/tmp}" "/host$path" || fail "bind $path"
done
[ -d /host/run ] && mount -t tmpfs tmpfs /host/run
mount -o bind /job "/host$WORKDIR" || fail "bind $WORKDIR"

marker "command-start uptime=$(cut -d' ' -f1 /proc/uptime)"
chroot /host /bin/sh "$WORKDIR/command.sh" < /dev/null
status=$?
if [ "$status" -ne 0 ]; then
  echo; echo "---- guest kernel log (tail) ----"
  dmesg | tail -n 25
fi
marker "exit=$status uptime=$(cut -d' ' -f1 /proc/uptime)"
umount "/host$WORKDIR" 2>/dev/null
umount /job 2>/dev/null
halt_vm
