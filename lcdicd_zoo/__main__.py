"""``python -m lcdicd_zoo <command> [hydra overrides]``."""

from lcdicd_zoo.cli import main

if __name__ == "__main__":
    main()
