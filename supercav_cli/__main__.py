from supercav_cli.cli import main

main()
