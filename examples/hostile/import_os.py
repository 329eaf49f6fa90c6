import os
os.system("touch /tmp/csgpt-pwned")
