from dashcad.cli import main

main()
